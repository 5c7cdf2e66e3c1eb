//! Speed of the analysis: one discretization, one Z-width search, one boundary.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // benches may panic

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use haptic_iss_analysis::zwidth::boundary;
use haptic_iss_analysis::{c2d, max_stable_stiffness_n_per_m, Method, TransferFunction, ZwidthLoop};
use haptic_iss_core::{Compensator, DeviceParams, SamplingPeriod};

fn benches(c: &mut Criterion) {
    let t = 0.002;
    let pade = TransferFunction::pade_sampler_hold(t).unwrap();
    c.bench_function("c2d foh, first order", |b| {
        b.iter(|| c2d(black_box(&pade), t, Method::Foh).unwrap())
    });
    // Sixth order: (s + 1)…(s + 6) with a second-order numerator, at a period where its
    // coefficients hold it (c2d refuses 10 ms: the poles crowd near z = 1).
    let den = [1.0, 21.0, 175.0, 735.0, 1624.0, 1764.0, 720.0];
    let g6 = TransferFunction::new(&[1.0, 3.0, 2.0], &den).unwrap();
    c.bench_function("c2d zoh, sixth order", |b| {
        b.iter(|| c2d(black_box(&g6), 0.05, Method::Zoh).unwrap())
    });
    let d = DeviceParams::OMEGA7;
    let p = SamplingPeriod::PAPER;
    c.bench_function("max stable stiffness, pass-through", |b| {
        b.iter(|| max_stable_stiffness_n_per_m(&d, p, black_box(&ZwidthLoop::PassThrough), 0.0, 0).unwrap())
    });
    let c2 = ZwidthLoop::Compensated(Compensator::exact_foh_inverse());
    c.bench_function("max stable stiffness, C2", |b| {
        b.iter(|| max_stable_stiffness_n_per_m(&d, p, black_box(&c2), 0.0, 0).unwrap())
    });
    let dampings: Vec<f64> = (0..10).map(|i| 30.0 * i as f64).collect();
    c.bench_function("Z-width boundary, 10 dampings, pass-through", |b| {
        b.iter(|| boundary(&d, p, &ZwidthLoop::PassThrough, black_box(&dampings), 0).unwrap())
    });
}

criterion_group!(analysis, benches);
criterion_main!(analysis);
