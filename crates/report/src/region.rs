//! The figures and CSVs of `haptic_iss_analysis::region::Region` (paper Figs 12 and
//! 13, and the weighted and sampled certificates' regions over them).

use crate::chart::{heat_map, HeatMap, Series};
use crate::io::{check_targets, ensure_dir, write_atomic_with, write_csv};
use anyhow::Result;
use haptic_iss_analysis::region::{Curve, Grid, Mark, Region, WeightedRegion};
use haptic_iss_core::error::ShortFloat;
use haptic_iss_core::iss::ConditionValues;
use std::path::{Path, PathBuf};

/// Writes the maps of `r` into `dir`: `region_<comp>.csv`, one heat map per condition
/// and one of the ISS region (paper Figs 12/13), and with the weighted or sampled
/// certificate their comparison figures and CSVs. Returns the files written.
pub fn write_region_files(dir: &Path, r: &Region, comp: &str) -> Result<Vec<PathBuf>> {
    ensure_dir(dir)?;
    let (map, tag) = (&r.map, comp.replace('-', "_"));
    // Every file of the set checked before any is written: the map, its five figures and
    // the comparison files of a weighted or sampled certificate.
    let sampled = r.summary.sampled_static_limit_n_per_m.is_some();
    let mut targets = vec![dir.join(format!("region_{tag}.csv"))];
    targets.extend(
        ["condition1", "condition2", "condition3", "condition4", "iss"]
            .map(|name| dir.join(format!("region_{tag}_{name}.png"))),
    );
    if r.weighted.is_some() {
        targets.extend(["weighted.csv", "weighted.png"].map(|f| dir.join(format!("region_{tag}_{f}"))));
        if sampled {
            targets.push(dir.join(format!("region_{tag}_sampled.png")));
        }
    }
    if sampled {
        targets.push(dir.join(format!("region_{tag}_sampled.csv")));
    }
    check_targets(&targets)?;
    let mut files = vec![dir.join(format!("region_{tag}.csv"))];
    write_atomic_with(&files[0], |w| {
        writeln!(
            w,
            "stiffness_n_per_m,rate_n_per_m_s,condition1,condition2,condition3,condition4,iss"
        )?;
        for (idx, c) in map.values.iter().enumerate() {
            let (i, j) = (idx % map.grid.nk, idx / map.grid.nk);
            let (k, rate, iss) = (map.grid.k(i), map.grid.rate(j), u8::from(c.all_hold()));
            let [k, rate, i, ii, iii, iv] = [k, rate, c.i, c.ii, c.iii, c.iv].map(ShortFloat);
            writeln!(w, "{k},{rate},{i},{ii},{iii},{iv},{iss}")?;
        }
        Ok(())
    })?;
    let mut lines = vec![Series::new(&r.boundary.name, r.boundary.points.clone(), 1)];
    lines.extend(r.marks.iter().map(|m| vertical(m, &map.grid)));
    let figure = if comp == "none" { "Fig 12" } else { "Fig 13" };
    type Panel = (&'static str, &'static str, fn(&ConditionValues) -> f64);
    let panels: [Panel; 5] = [
        ("condition1", "Condition I: k + b_eff", |c| c.i),
        ("condition2", "Condition II: A = b_eff - m_d", |c| c.ii),
        ("condition3", "Condition III: C - 1/2 - (1+D^2)/(2A)", |c| c.iii),
        ("condition4", "Condition IV: (1+D^2)/(2A) + 1/2", |c| c.iv),
        ("iss", "ISS region (all four conditions), value of III", |c| {
            if c.all_hold() {
                c.iii
            } else {
                f64::NAN
            }
        }),
    ];
    for (name, title, value) in panels {
        // Only positive values are shown (as in the paper); colour is log10 of the value.
        let cells: Vec<Option<f64>> = map
            .values
            .iter()
            .map(|c| Some(value(c)).filter(|v| *v > 0.0 && v.is_finite()).map(f64::log10))
            .collect();
        let title = format!("{title} ({figure}, compensator {comp})");
        let path = dir.join(format!("region_{tag}_{name}.png"));
        draw(&path, &title, &map.grid, &cells, &lines, "log10(value)")?;
        files.push(path);
    }
    if let Some(w) = &r.weighted {
        files.extend(write_weighted(dir, &tag, w, comp, sampled)?);
    }
    if sampled {
        let path = dir.join(format!("region_{tag}_sampled.csv"));
        // A stiffness that is not certified has no rate range: empty fields.
        let rows = r
            .summary
            .sampled_rate_boundary
            .iter()
            .map(|p| vec![Some(p.stiffness_n_per_m), p.min_rate_n_per_m_s, p.max_rate_n_per_m_s]);
        write_csv(
            &path,
            &["stiffness_n_per_m", "min_rate_n_per_m_s", "max_rate_n_per_m_s"],
            rows,
        )?;
        files.push(path);
    }
    Ok(files)
}

/// A stiffness mark as a vertical line, coloured and dashed by what it is.
fn vertical(m: &Mark, grid: &Grid) -> Series {
    let (color, solid) = match m.name.split(' ').next().unwrap_or("") {
        "alpha" => (3, true),
        "paper" => (3, false),
        "weighted" => (1, false),
        "exact" => (2, true),
        "sampled" => (4, true),
        _ => (0, false),
    };
    let k = m.stiffness_n_per_m;
    let s = Series::new(&m.name, vec![(k, grid.rate_range.0), (k, grid.rate_range.1)], color);
    if solid {
        s
    } else {
        s.dashed()
    }
}

fn draw(path: &Path, title: &str, grid: &Grid, values: &[Option<f64>], lines: &[Series], label: &str) -> Result<()> {
    heat_map(
        path,
        &HeatMap {
            title,
            x_label: "displayed stiffness k [N/m]",
            y_label: "stiffness rate dk/dt [N/(m s)]",
            x_range: grid.k_range,
            y_range: grid.rate_range,
            values,
            nx: grid.nk,
            overlays: lines,
            color_label: label,
        },
    )
}

/// `region_<tag>_weighted.csv/png`: colour classes 3 = the paper's region, 2 = the
/// weighted one at λ (outside the paper's), 1 = the envelope over λ only; with
/// `sampled` also `region_<tag>_sampled.png`, the sampled loop's rate range on top.
fn write_weighted(dir: &Path, tag: &str, w: &WeightedRegion, comp: &str, sampled: bool) -> Result<Vec<PathBuf>> {
    let g = &w.grid;
    let csv = dir.join(format!("region_{tag}_weighted.csv"));
    write_atomic_with(&csv, |out| {
        writeln!(
            out,
            "stiffness_n_per_m,rate_n_per_m_s,paper_iss,weighted_iss,envelope_iss"
        )?;
        for (idx, c) in w.cells.iter().enumerate() {
            let (k, r) = (g.k(idx % g.nk), g.rate(idx / g.nk));
            let b = |x: bool| u8::from(x);
            writeln!(out, "{k},{r},{},{},{}", b(c.paper), b(c.weighted), b(c.envelope))?;
        }
        Ok(())
    })?;
    let series = |c: &Curve, color: usize| Series::new(&c.name, c.points.clone(), color);
    let mut lines: Vec<Series> = w
        .curves
        .iter()
        .take(3)
        .zip([3, 1, 0])
        .map(|(c, i)| series(c, i))
        .collect();
    let sampled_mark = |m: &&Mark| m.name.starts_with("sampled");
    lines.extend(w.marks.iter().filter(|m| !sampled_mark(m)).map(|m| vertical(m, g)));
    let values: Vec<Option<f64>> = w.cells.iter().map(|c| c.class()).collect();
    let name = comp;
    let png = dir.join(format!("region_{tag}_weighted.png"));
    draw(
        &png,
        &format!("ISS regions, paper vs weighted (compensator {name})"),
        g,
        &values,
        &lines,
        "class 3/2/1",
    )?;
    let mut files = vec![csv, png];
    if sampled {
        lines.extend(w.curves.iter().skip(3).map(|c| series(c, 4)));
        lines.extend(w.marks.iter().filter(sampled_mark).map(|m| vertical(m, g)));
        let png = dir.join(format!("region_{tag}_sampled.png"));
        let title = format!("ISS regions, paper vs weighted vs sampled loop (compensator {name})");
        draw(&png, &title, g, &values, &lines, "class 3/2/1")?;
        files.push(png);
    }
    Ok(files)
}
