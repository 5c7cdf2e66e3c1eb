//! Replay of a recorded trajectory through a controller (`haptic-iss replay`,
//! `haptic_iss.replay`): each sample's position, environment force and velocity go into
//! one [`Controller::step`]; the record holds, per sample, the rendered force and the
//! controller's diagnostics under the names of [`Diagnostics`] (`displayed_stiffness_n_per_m`
//! is `k_dis = F_e/x`, `rendered_stiffness_n_per_m` is `k_c`, eqs 25–27). Key table:
//! docs/SCHEMAS.md, `replay`.

use haptic_iss_analysis::json::Limit;
use haptic_iss_core::controllers::{AnyController, ControllerSpec};
use haptic_iss_core::error::ShortFloat;
use haptic_iss_core::{Controller, DeviceParams, Diagnostics, Sample, SCHEMA_VERSION};
use serde::Serialize;

/// One recorded sample. `position_m` is the penetration (positive inside the wall),
/// `env_force_n` the environment's force there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryRow {
    /// Time, s (strictly increasing).
    pub time_s: f64,
    /// Penetration, m.
    pub position_m: f64,
    /// Environment force, N.
    pub env_force_n: f64,
    /// Measured velocity, m/s; `None`: the backward difference of the position, as a
    /// device estimates it (0 at the first sample).
    pub velocity_m_per_s: Option<f64>,
}

/// A controller and the trajectory to run through it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayRequest {
    /// The controller (kind, device, period, options).
    pub spec: ControllerSpec,
    /// The samples, in time order.
    pub trajectory: Vec<TrajectoryRow>,
}

/// The record of a replay: one array per column, all of the trajectory's length.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The controller's name.
    pub controller: &'static str,
    /// Number of samples.
    pub samples: usize,
    /// Samples where the rendered stiffness was below the displayed one (a limit acted).
    pub limited_samples: usize,
    /// Steps whose input or result was non-finite and replaced (at the end).
    pub nonfinite_inputs: u64,
    /// s.
    pub time_s: Vec<f64>,
    /// m.
    pub position_m: Vec<f64>,
    /// N.
    pub env_force_n: Vec<f64>,
    /// The velocity fed to the controller, m/s.
    pub velocity_m_per_s: Vec<f64>,
    /// The commanded force, N.
    pub rendered_force_n: Vec<f64>,
    /// In contact at that sample.
    pub in_contact: Vec<bool>,
    /// `k_dis(n) = F_e(n)/x(n)`, N/m (0 out of contact).
    pub displayed_stiffness_n_per_m: Vec<f64>,
    /// `k_c(n)`, N/m.
    pub rendered_stiffness_n_per_m: Vec<f64>,
    /// The limit `max k(n)` in force, N/m, or `"unbounded"`.
    pub max_stiffness_n_per_m: Vec<Limit>,
    /// Which limit was active (`ActiveLimit::as_str`).
    pub active_limit: Vec<&'static str>,
    /// `k_c(n)·x(n)` before any compensator, N.
    pub uncompensated_force_n: Vec<f64>,
    /// Energy of a passivity observer, J (0 for controllers without one).
    pub observed_energy_j: Vec<f64>,
}

/// Runs the trajectory through a fresh controller built from the request's spec.
pub fn replay(request: &ReplayRequest) -> Result<ReplayReport, String> {
    let mut controller = AnyController::from_spec(&request.spec).map_err(|e| e.to_string())?;
    check_spacing(&request.trajectory, request.spec.period.seconds())?;
    Ok(replay_with(&mut controller, &request.trajectory))
}

/// Relative difference allowed between the median time step of a trajectory and the
/// controller's period: a recorded log jitters, but a 2 ms log run at 1 ms is another
/// controller (its rate limit, cap and compensator all scale with `T`).
pub const PERIOD_TOLERANCE: f64 = 0.1;

/// `Err` naming both when the median step of `trajectory`'s `time_s` is not the
/// period `period_s` within [`PERIOD_TOLERANCE`].
fn check_spacing(trajectory: &[TrajectoryRow], period_s: f64) -> Result<(), String> {
    let mut steps: Vec<f64> = trajectory.windows(2).map(|w| w[1].time_s - w[0].time_s).collect();
    if steps.is_empty() {
        return Ok(());
    }
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    if (median / period_s - 1.0).abs() <= PERIOD_TOLERANCE {
        Ok(())
    } else {
        // Rounded to the nanosecond: a log's steps carry the rounding of its time column.
        let shown = libm::round(median * 1e9) / 1e9;
        Err(format!(
            "time_s median step = {} s is invalid, expected the controller's period_s = {} s within {} % (set the period to the log's)",
            ShortFloat(shown),
            ShortFloat(period_s),
            100.0 * PERIOD_TOLERANCE
        ))
    }
}

/// Runs the trajectory through `controller` (as it is: not reset).
pub fn replay_with(controller: &mut AnyController, trajectory: &[TrajectoryRow]) -> ReplayReport {
    let n = trajectory.len();
    let mut r = ReplayReport {
        schema_version: SCHEMA_VERSION,
        controller: controller.name(),
        samples: n,
        limited_samples: 0,
        nonfinite_inputs: 0,
        time_s: Vec::with_capacity(n),
        position_m: Vec::with_capacity(n),
        env_force_n: Vec::with_capacity(n),
        velocity_m_per_s: Vec::with_capacity(n),
        rendered_force_n: Vec::with_capacity(n),
        in_contact: Vec::with_capacity(n),
        displayed_stiffness_n_per_m: Vec::with_capacity(n),
        rendered_stiffness_n_per_m: Vec::with_capacity(n),
        max_stiffness_n_per_m: Vec::with_capacity(n),
        active_limit: Vec::with_capacity(n),
        uncompensated_force_n: Vec::with_capacity(n),
        observed_energy_j: Vec::with_capacity(n),
    };
    let mut previous: Option<&TrajectoryRow> = None;
    for row in trajectory {
        let v = velocity_of(row, previous);
        let f = controller.step(&Sample::new(row.position_m, row.env_force_n).with_velocity(v));
        let d: Diagnostics = controller.diagnostics();
        r.time_s.push(row.time_s);
        r.position_m.push(row.position_m);
        r.env_force_n.push(row.env_force_n);
        r.velocity_m_per_s.push(v);
        r.rendered_force_n.push(f);
        r.in_contact.push(d.in_contact);
        r.displayed_stiffness_n_per_m.push(d.displayed_stiffness_n_per_m);
        r.rendered_stiffness_n_per_m.push(d.rendered_stiffness_n_per_m);
        r.max_stiffness_n_per_m.push(Limit::from_f64(d.max_stiffness_n_per_m));
        r.active_limit.push(d.active_limit.as_str());
        r.uncompensated_force_n.push(d.uncompensated_force_n);
        r.observed_energy_j.push(d.observed_energy_j);
        if d.rendered_stiffness_n_per_m < d.displayed_stiffness_n_per_m {
            r.limited_samples += 1;
        }
        r.nonfinite_inputs = d.nonfinite_inputs;
        previous = Some(row);
    }
    r
}

/// Largest velocity of a recorded trajectory, m/s, in size: a log's largest position
/// (`DeviceParams::MAX_RECORDED_POSITION_M`) covered in a millisecond.
pub const MAX_RECORDED_VELOCITY_M_PER_S: f64 = 1e6;

/// The velocity a sample feeds the controller: the recorded one, else the backward
/// difference of the position (0 at the first sample), as a device estimates it.
fn velocity_of(row: &TrajectoryRow, previous: Option<&TrajectoryRow>) -> f64 {
    row.velocity_m_per_s.unwrap_or_else(|| match previous {
        Some(p) => (row.position_m - p.position_m) / (row.time_s - p.time_s),
        None => 0.0,
    })
}

/// Checks a trajectory: at least one sample, finite values within a log's bounds
/// (`DeviceParams::MAX_RECORDED_POSITION_M`, `MAX_RECORDED_FORCE_N`,
/// [`MAX_RECORDED_VELOCITY_M_PER_S`]), strictly increasing time.
/// The error names the 0-based sample and the column.
pub fn check_trajectory(trajectory: &[TrajectoryRow]) -> Result<(), String> {
    if trajectory.is_empty() {
        return Err("no samples, expected at least one".into());
    }
    for (i, row) in trajectory.iter().enumerate() {
        for (name, v) in [
            ("time_s", Some(row.time_s)),
            ("position_m", Some(row.position_m)),
            ("env_force_n", Some(row.env_force_n)),
            ("velocity_m_per_s", row.velocity_m_per_s),
        ] {
            if let Some(v) = v.filter(|v| !v.is_finite()) {
                return Err(format!("sample {i}, {name}: {v} is invalid, expected a finite number"));
            }
        }
        // A log's bounds (identification's too): beyond them the velocity estimate and
        // the stiffness k_dis = F_e/x overflow or print hundreds of digits. A derived
        // velocity is bounded too: one tiny time step (the spacing check reads the median
        // only) would feed an infinite backward difference.
        let velocity_name = if row.velocity_m_per_s.is_some() {
            "velocity_m_per_s"
        } else {
            "velocity_m_per_s (backward difference of position_m)"
        };
        let previous = i.checked_sub(1).and_then(|j| trajectory.get(j));
        if let Some(prev) = previous {
            if row.time_s.partial_cmp(&prev.time_s) != Some(std::cmp::Ordering::Greater) {
                return Err(format!(
                    "sample {i}, time_s: {} is invalid, expected a time greater than the previous {}",
                    ShortFloat(row.time_s),
                    ShortFloat(prev.time_s)
                ));
            }
        }
        for (name, v, max, unit) in [
            ("position_m", row.position_m, DeviceParams::MAX_RECORDED_POSITION_M, "m"),
            ("env_force_n", row.env_force_n, DeviceParams::MAX_RECORDED_FORCE_N, "N"),
            (
                velocity_name,
                velocity_of(row, previous),
                MAX_RECORDED_VELOCITY_M_PER_S,
                "m/s",
            ),
        ] {
            if v.is_nan() || v.abs() > max {
                return Err(format!(
                    "sample {i}, {name}: {} is invalid, expected at most {max:e} {unit} in size (SI units)",
                    ShortFloat(v)
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use haptic_iss_core::controllers::ControllerKind;

    #[test]
    fn passthrough_renders_the_environment_force() {
        let spec = ControllerSpec::paper(ControllerKind::PassThrough);
        let trajectory: Vec<TrajectoryRow> = (0..5)
            .map(|i| TrajectoryRow {
                time_s: 0.002 * f64::from(i),
                position_m: 0.001,
                env_force_n: 0.5 * f64::from(i),
                velocity_m_per_s: None,
            })
            .collect();
        check_trajectory(&trajectory).unwrap();
        let r = replay(&ReplayRequest { spec, trajectory }).unwrap();
        assert_eq!(r.samples, 5);
        for (i, f) in r.rendered_force_n.iter().enumerate() {
            assert!((f - 0.5 * i as f64).abs() < 1e-12, "{f}");
        }
        assert_eq!(r.velocity_m_per_s, vec![0.0; 5]);
    }

    #[test]
    fn values_beyond_a_logs_bounds_are_refused_naming_sample_and_column() {
        let row = |i: u32, x: f64, f: f64, v: Option<f64>| TrajectoryRow {
            time_s: 0.002 * f64::from(i),
            position_m: x,
            env_force_n: f,
            velocity_m_per_s: v,
        };
        let at_bounds = [row(0, 1e3, 1e6, Some(1e6)), row(1, -1e3, -1e6, Some(-1e6))];
        check_trajectory(&at_bounds).unwrap();
        for (bad, needle) in [
            (
                row(1, -1e308, 1.0, None),
                "sample 1, position_m: -1e308 is invalid, expected at most 1e3 m",
            ),
            (
                row(1, 0.0, 2e6, None),
                "sample 1, env_force_n: 2000000 is invalid, expected at most 1e6 N",
            ),
            (
                row(1, 0.0, 1.0, Some(1e7)),
                "sample 1, velocity_m_per_s: 10000000 is invalid",
            ),
            // 1 km in a subnormal time step: an infinite backward difference.
            (
                TrajectoryRow {
                    time_s: 5e-324,
                    ..row(1, 1e3, 1.0, None)
                },
                "sample 1, velocity_m_per_s (backward difference of position_m): inf is invalid",
            ),
        ] {
            let e = check_trajectory(&[row(0, 0.0, 0.0, None), bad]).unwrap_err();
            assert!(e.contains(needle), "{e}");
        }
    }
}
