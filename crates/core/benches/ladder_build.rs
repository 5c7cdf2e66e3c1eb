//! Building C4's stiffness ladder (`StiffnessLadder::build`): the set-up a sweep or a
//! fault matrix pays once per C4 configuration (docs/PERFORMANCE.md, "C4's ladder").
//!
//! ```text
//! cargo bench -p haptic-iss-core --bench ladder_build
//! ```
//!
//! The Omega.7 at 2 ms with the default options (±5 % model margin: five devices) and
//! the scenarios' 10 µm encoder: `c4`, `c4-foh` (the rounded FOH inverse, the widest
//! ladder, 512 rungs) and `c4` with one sample of delay.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use haptic_iss_core::sampled::{LadderOptions, StiffnessLadder};
use haptic_iss_core::{Compensator, DeviceParams, SamplingPeriod};
use std::hint::black_box;
use std::time::Duration;

fn ladders(c: &mut Criterion) {
    let device = DeviceParams::OMEGA7;
    let period = SamplingPeriod::PAPER;
    let options = LadderOptions {
        encoder_resolution_m: 1e-5,
        ..LadderOptions::default()
    };
    let mut group = c.benchmark_group("ladder_build");
    group.sample_size(20).measurement_time(Duration::from_secs(3));
    for (name, compensator, delay) in [
        ("c4", None, 0),
        ("c4-foh", Some(Compensator::paper_rounded()), 0),
        ("c4_delay1", None, 1),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                StiffnessLadder::build(device, period, compensator, black_box(delay), black_box(options)).unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, ladders);
criterion_main!(benches);
