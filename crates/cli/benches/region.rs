//! The 1000 × 1000 ISS region map (conditions I–IV of Table 1 at every cell), the
//! computation behind `haptic-iss region` and Figs 12/13. Target (docs/PERFORMANCE.md):
//! ≤ 20 ms per map with rayon on this 2-core machine.
//!
//! ```text
//! cargo bench -p haptic-iss --bench region
//! ```
//!
//! `fig12` is the grid without compensator (k 0–600 N/m, k̇ ±2000 N/(m·s)), `fig13` the
//! grid with the paper's rounded C(z) (k 0–15 kN/m, k̇ ±40 kN/(m·s), `H'(0) = −5.75e-3·T`,
//! docs/ERRATA.md §3); `threads_1` runs the same map on a one-thread rayon pool, to show how the
//! work scales.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use criterion::{criterion_group, criterion_main, Criterion};
use haptic_iss::cmd::region::{compute_region, Grid};
use haptic_iss_core::iss::ConditionValues;
use haptic_iss_core::{Compensator, DeviceParams, IssModel, SamplingPeriod};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Duration;

const RESOLUTION: usize = 1000;

fn region(c: &mut Criterion) {
    let (device, period) = (DeviceParams::OMEGA7, SamplingPeriod::PAPER);
    let uncompensated = IssModel::uncompensated(device, period);
    let hprime_s = Compensator::paper_rounded().hprime_s(period.seconds());
    let compensated = IssModel::new(device, period, hprime_s).unwrap();
    let maps = [
        ("fig12", uncompensated, Grid::paper(false, RESOLUTION)),
        ("fig13", compensated, Grid::paper(true, RESOLUTION)),
    ];
    let one_thread = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();

    let mut group = c.benchmark_group("region_1000x1000");
    group.sample_size(20);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    for (name, model, grid) in maps {
        group.bench_function(name, |b| b.iter(|| black_box(compute_region(black_box(&model), grid))));
        group.bench_function(format!("{name}_threads_1"), |b| {
            b.iter(|| one_thread.install(|| black_box(compute_region(black_box(&model), grid))))
        });
    }
    group.finish();

    // What dominates: the 32 MB result buffer (allocation, page faults, initial fill) versus
    // the condition arithmetic, written into a buffer that is already mapped.
    let mut group = c.benchmark_group("region_parts");
    group.sample_size(20);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    let (_, model, grid) = maps[0];
    let zero = ConditionValues {
        i: 0.0,
        ii: 0.0,
        iii: 0.0,
        iv: 0.0,
    };
    group.bench_function("buffer_only", |b| b.iter(|| black_box(vec![zero; grid.nk * grid.nr])));
    let mut buffer = vec![zero; grid.nk * grid.nr];
    // The reference loop (prefilled buffer, the form `compute_region` had before writing into
    // uninitialised capacity) must give the same map, bit for bit, on both grids.
    for (name, model, grid) in maps {
        let mut reference = vec![zero; grid.nk * grid.nr];
        reference.par_chunks_mut(grid.nk).enumerate().for_each(|(j, row)| {
            let r = grid.rate(j);
            for (i, v) in row.iter_mut().enumerate() {
                *v = model.conditions(grid.k(i), r);
            }
        });
        let map = compute_region(&model, grid);
        let same =
            map.values.len() == reference.len()
                && map.values.iter().zip(&reference).all(|(a, b)| {
                    [a.i, a.ii, a.iii, a.iv].map(f64::to_bits) == [b.i, b.ii, b.iii, b.iv].map(f64::to_bits)
                });
        assert!(same, "{name}: compute_region differs from the reference loop");
    }
    group.bench_function("conditions_into_mapped_buffer", |b| {
        b.iter(|| {
            buffer.par_chunks_mut(grid.nk).enumerate().for_each(|(j, row)| {
                let r = grid.rate(j);
                for (i, v) in row.iter_mut().enumerate() {
                    *v = model.conditions(grid.k(i), r);
                }
            });
            black_box(&buffer);
        })
    });
    // An alternative (docs/PERFORMANCE.md): collect the cells straight into fresh memory
    // (no prefill pass), with the column stiffnesses and row rates precomputed once.
    let ks: Vec<f64> = (0..grid.nk).map(|i| grid.k(i)).collect();
    let rates: Vec<f64> = (0..grid.nr).map(|j| grid.rate(j)).collect();
    group.bench_function("collect_without_prefill", |b| {
        b.iter(|| {
            let nk = grid.nk;
            let v: Vec<ConditionValues> = (0..grid.nk * grid.nr)
                .into_par_iter()
                .map(|idx| model.conditions(ks[idx % nk], rates[idx / nk]))
                .collect();
            black_box(v)
        })
    });
    // The same loop as `compute_region`, writing into uninitialised capacity (no prefill pass).
    group.bench_function("rows_into_uninit_capacity", |b| {
        b.iter(|| {
            let n = grid.nk * grid.nr;
            let mut v: Vec<ConditionValues> = Vec::with_capacity(n);
            v.spare_capacity_mut()[..n]
                .par_chunks_mut(grid.nk)
                .enumerate()
                .for_each(|(j, row)| {
                    let r = grid.rate(j);
                    for (i, c) in row.iter_mut().enumerate() {
                        c.write(model.conditions(grid.k(i), r));
                    }
                });
            // SAFETY: the chunks cover the first n elements of the capacity, each written once above.
            unsafe { v.set_len(n) };
            black_box(v)
        })
    });
    group.finish();
}

criterion_group!(benches, region);
criterion_main!(benches);
