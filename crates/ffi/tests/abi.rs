//! The C ABI called from Rust through the rlib: handles, error codes, messages.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test helpers

use haptic_iss_ffi::*;
use std::ffi::CStr;
use std::ptr;

fn spec(kind: &CStr) -> HissControllerSpec {
    let mut s = std::mem::MaybeUninit::<HissControllerSpec>::uninit();
    assert_eq!(unsafe { hiss_controller_spec_default(s.as_mut_ptr()) }, HissStatus::Ok);
    let mut s = unsafe { s.assume_init() };
    s.kind = kind.as_ptr();
    s
}

fn new(spec: &HissControllerSpec) -> Result<*mut HissController, (HissStatus, String)> {
    let mut h = ptr::null_mut();
    let mut err = [0 as std::ffi::c_char; 200];
    let st = unsafe { hiss_controller_new(spec, &mut h, err.as_mut_ptr(), err.len()) };
    let msg = unsafe { CStr::from_ptr(err.as_ptr()) }.to_str().unwrap().to_string();
    if st == HissStatus::Ok {
        assert!(!h.is_null() && msg.is_empty());
        Ok(h)
    } else {
        assert!(h.is_null());
        Err((st, msg))
    }
}

/// `hiss_controller_spec_default` is the library's `ControllerSpec::paper`: for every
/// kind, the C controller of the default spec renders a press to the bit as the one the
/// library builds (the CLI's and Python's defaults).
#[test]
fn the_default_spec_is_the_librarys_for_every_kind() {
    use haptic_iss_core::controllers::{AnyController, ControllerKind, ControllerSpec};
    use haptic_iss_core::{Controller, Sample};
    let mut kinds = 0;
    for i in 0..hiss_controller_kind_count() {
        let mut buf = [0 as std::ffi::c_char; 32];
        assert_eq!(
            unsafe { hiss_controller_kind_name(i, buf.as_mut_ptr(), buf.len()) },
            HissStatus::Ok
        );
        let name = unsafe { CStr::from_ptr(buf.as_ptr()) };
        let kind = ControllerKind::parse(name.to_str().unwrap()).unwrap();
        let mut lib = AnyController::from_spec(&ControllerSpec::paper(kind)).unwrap();
        let h = new(&spec(name)).unwrap();
        let mut moved = false;
        for n in 0..2000 {
            // In 10 mm and out over 4 s, a Hunt–Crossley wall of the paper's k_e.
            let x = 0.01 * (std::f64::consts::PI * n as f64 / 1000.0).sin() - 0.001;
            let f_e = if x > 0.0 { 5000.0 * x.powf(1.5) } else { 0.0 };
            let s = HissSample {
                position_m: x,
                velocity_m_per_s: 0.0,
                env_force_n: f_e,
            };
            let mut f = f64::NAN;
            assert_eq!(unsafe { hiss_controller_step(h, &s, &mut f) }, HissStatus::Ok);
            let want = lib.step(&Sample::new(x, f_e));
            assert_eq!(f.to_bits(), want.to_bits(), "{name:?} at sample {n}");
            moved |= f > 0.0;
        }
        assert!(moved, "{name:?} rendered no force");
        assert_eq!(unsafe { hiss_controller_destroy(h) }, HissStatus::Ok);
        kinds += 1;
    }
    assert!(kinds >= 10, "{kinds} kinds");
}

#[test]
fn every_kind_is_created_by_name_and_steps() {
    let n = hiss_controller_kind_count();
    assert!(n >= 4);
    for i in 0..n {
        let mut buf = [0 as std::ffi::c_char; 32];
        assert_eq!(
            unsafe { hiss_controller_kind_name(i, buf.as_mut_ptr(), buf.len()) },
            HissStatus::Ok
        );
        let name = unsafe { CStr::from_ptr(buf.as_ptr()) };
        let h = new(&spec(name)).unwrap();
        let mut f = f64::NAN;
        let s = HissSample {
            position_m: -0.001,
            velocity_m_per_s: 0.0,
            env_force_n: 0.0,
        };
        assert_eq!(unsafe { hiss_controller_step(h, &s, &mut f) }, HissStatus::Ok);
        assert_eq!(f, 0.0, "out of contact every controller commands 0 N");
        let mut got = [0 as std::ffi::c_char; 32];
        assert_eq!(
            unsafe { hiss_controller_name(h, got.as_mut_ptr(), got.len()) },
            HissStatus::Ok
        );
        assert_eq!(unsafe { CStr::from_ptr(got.as_ptr()) }, name);
        assert_eq!(unsafe { hiss_controller_destroy(h) }, HissStatus::Ok);
    }
    let mut tiny = [0 as std::ffi::c_char; 2];
    assert_eq!(
        unsafe { hiss_controller_kind_name(0, tiny.as_mut_ptr(), tiny.len()) },
        HissStatus::BufferTooSmall
    );
    assert_eq!(
        unsafe { hiss_controller_kind_name(n, tiny.as_mut_ptr(), tiny.len()) },
        HissStatus::InvalidArgument
    );
}

#[test]
fn c1_by_hand_and_block_equals_steps() {
    // k_dis = 100 N/m at 1 mm: the first contact sample renders 0 (g(0)·T < 0), then k_dis passes.
    let h = new(&spec(c"c1")).unwrap();
    let s = HissSample {
        position_m: 0.001,
        velocity_m_per_s: 0.0,
        env_force_n: 0.1,
    };
    let mut f = [f64::NAN; 3];
    assert_eq!(
        unsafe { hiss_controller_step_block(h, [s; 3].as_ptr(), f.as_mut_ptr(), 3) },
        HissStatus::Ok
    );
    assert_eq!(f[0], 0.0);
    assert!((f[1] - 0.1).abs() < 1e-12 && (f[2] - 0.1).abs() < 1e-12);
    let mut d = std::mem::MaybeUninit::<HissDiagnostics>::uninit();
    assert_eq!(
        unsafe { hiss_controller_diagnostics(h, d.as_mut_ptr()) },
        HissStatus::Ok
    );
    let d = unsafe { d.assume_init() };
    assert!(d.in_contact);
    assert_eq!(d.displayed_stiffness_n_per_m, 100.0);
    assert_eq!(
        unsafe { CStr::from_ptr(hiss_active_limit_name(d.active_limit)) },
        c"none"
    );
    assert_eq!(unsafe { hiss_controller_reset(h) }, HissStatus::Ok);
    let mut one = f64::NAN;
    assert_eq!(unsafe { hiss_controller_step(h, &s, &mut one) }, HissStatus::Ok);
    assert_eq!(one, 0.0, "reset returns to the first-contact state");
    // A NaN input holds the previous force and is counted.
    let nan = HissSample {
        position_m: f64::NAN,
        ..s
    };
    assert_eq!(unsafe { hiss_controller_step(h, &nan, &mut one) }, HissStatus::Ok);
    assert_eq!(one, 0.0);
    unsafe { hiss_controller_destroy(h) };
}

#[test]
fn bad_parameters_name_the_value() {
    type Case = (fn(&mut HissControllerSpec), HissStatus, &'static [&'static str]);
    let cases: [Case; 9] = [
        (
            |s| s.device.mass_kg = 0.0,
            HissStatus::InvalidArgument,
            &["mass_kg", "0"],
        ),
        (
            |s| s.device.damping_ns_per_m = f64::NAN,
            HissStatus::InvalidArgument,
            &["damping_ns_per_m", "NaN"],
        ),
        (
            |s| s.period_s = 2.5,
            HissStatus::InvalidArgument,
            &["period_s", "2.5", "1e-6 <= T < 2"],
        ),
        (
            |s| s.compensator.kind = 9,
            HissStatus::InvalidArgument,
            &["compensator.kind = 9"],
        ),
        (
            |s| s.compensator.kind = HISS_COMPENSATOR_NONE,
            HissStatus::InvalidArgument,
            &["c2"],
        ),
        (
            |s| s.force_limit_n = -1.0,
            HissStatus::InvalidArgument,
            &["force_limit_n", "-1"],
        ),
        // The wall by this struct's field names, not the core's.
        (
            |s| s.environment.stiffness = 1e308,
            HissStatus::InvalidArgument,
            &["environment.stiffness = 1e308 is invalid", "at most 1e9"],
        ),
        (
            |s| {
                s.environment.kind = HISS_ENVIRONMENT_LINEAR;
                s.environment.damping = -1.0;
            },
            HissStatus::InvalidArgument,
            &["environment.damping = -1 is invalid"],
        ),
        (
            |s| s.kind = c"tdpa-but-misspelt".as_ptr(),
            HissStatus::UnknownKind,
            &["tdpa-but-misspelt", "c1"],
        ),
    ];
    for (edit, want, words) in cases {
        let mut s = spec(c"c2");
        edit(&mut s);
        let (st, msg) = new(&s).unwrap_err();
        assert_eq!(st, want, "{msg}");
        for w in words {
            assert!(msg.contains(w), "{msg:?} should contain {w:?}");
        }
    }
    // A message longer than the buffer is truncated and still NUL-terminated.
    let mut s = spec(c"c2");
    s.device.mass_kg = -1.0;
    let mut h = ptr::null_mut();
    let mut err = [1 as std::ffi::c_char; 8];
    assert_eq!(
        unsafe { hiss_controller_new(&s, &mut h, err.as_mut_ptr(), err.len()) },
        HissStatus::InvalidArgument
    );
    assert_eq!(unsafe { CStr::from_ptr(err.as_ptr()) }.to_bytes().len(), 7);
    // NULL everywhere.
    assert_eq!(
        unsafe { hiss_controller_new(ptr::null(), &mut h, ptr::null_mut(), 0) },
        HissStatus::NullPointer
    );
    assert_eq!(
        unsafe { hiss_controller_new(&s, ptr::null_mut(), ptr::null_mut(), 0) },
        HissStatus::NullPointer
    );
    let mut s = spec(c"c1");
    s.kind = ptr::null();
    assert_eq!(new(&s).unwrap_err().0, HissStatus::NullPointer);
}

#[test]
fn null_and_foreign_handles_give_error_codes() {
    let s = HissSample::default();
    let mut f = 0.0;
    assert_eq!(
        unsafe { hiss_controller_step(ptr::null_mut(), &s, &mut f) },
        HissStatus::NullPointer
    );
    assert_eq!(
        unsafe { hiss_controller_reset(ptr::null_mut()) },
        HissStatus::NullPointer
    );
    assert_eq!(unsafe { hiss_controller_destroy(ptr::null_mut()) }, HissStatus::Ok);
    // A pointer to memory that is not a controller: wrong magic.
    let mut fake = [0u64; 64];
    let p = fake.as_mut_ptr().cast::<HissController>();
    assert_eq!(
        unsafe { hiss_controller_step(p, &s, &mut f) },
        HissStatus::InvalidHandle
    );
    assert_eq!(unsafe { hiss_controller_destroy(p) }, HissStatus::InvalidHandle);
    // Misaligned.
    let odd = unsafe { fake.as_mut_ptr().cast::<u8>().add(1) }.cast::<HissController>();
    assert_eq!(unsafe { hiss_controller_reset(odd) }, HissStatus::InvalidHandle);
    // A three-axis handle is not a controller handle.
    let mut m = ptr::null_mut();
    assert_eq!(
        unsafe { hiss_multi_axis_new(&spec(c"c1"), &mut m, ptr::null_mut(), 0) },
        HissStatus::Ok
    );
    assert_eq!(unsafe { hiss_controller_reset(m.cast()) }, HissStatus::InvalidHandle);
    // Missing sample / output pointers on a valid handle.
    let h = new(&spec(c"c1")).unwrap();
    assert_eq!(
        unsafe { hiss_controller_step(h, ptr::null(), &mut f) },
        HissStatus::NullPointer
    );
    assert_eq!(
        unsafe { hiss_controller_step(h, &s, ptr::null_mut()) },
        HissStatus::NullPointer
    );
    assert_eq!(
        unsafe { hiss_controller_diagnostics(h, ptr::null_mut()) },
        HissStatus::NullPointer
    );
    // The same checks for three-axis handles: a controller handle, foreign memory, a
    // misaligned pointer and NULL are refused.
    assert_eq!(unsafe { hiss_multi_axis_reset(h.cast()) }, HissStatus::InvalidHandle);
    let pm = fake.as_mut_ptr().cast::<HissMultiAxis3>();
    assert_eq!(unsafe { hiss_multi_axis_reset(pm) }, HissStatus::InvalidHandle);
    assert_eq!(unsafe { hiss_multi_axis_destroy(pm) }, HissStatus::InvalidHandle);
    let odd_m = unsafe { fake.as_mut_ptr().cast::<u8>().add(1) }.cast::<HissMultiAxis3>();
    assert_eq!(unsafe { hiss_multi_axis_reset(odd_m) }, HissStatus::InvalidHandle);
    assert_eq!(
        unsafe { hiss_multi_axis_reset(ptr::null_mut()) },
        HissStatus::NullPointer
    );
    unsafe {
        hiss_controller_destroy(h);
        hiss_multi_axis_destroy(m);
    }
}

#[test]
fn three_axes_along_z_equal_one_axis() {
    let sp = spec(c"c2");
    let one = new(&sp).unwrap();
    let mut m = ptr::null_mut();
    assert_eq!(
        unsafe { hiss_multi_axis_new(&sp, &mut m, ptr::null_mut(), 0) },
        HissStatus::Ok
    );
    let mut samples = Vec::new();
    let mut want = Vec::new();
    for n in 0..200 {
        let x = 0.005 * (n as f64 / 100.0 - 0.2);
        let f_e = if x > 0.0 { 5000.0 * x.powf(1.5) } else { 0.0 };
        let s = HissSample {
            position_m: x,
            velocity_m_per_s: 0.0,
            env_force_n: f_e,
        };
        let mut f = 0.0;
        unsafe { hiss_controller_step(one, &s, &mut f) };
        want.push(f);
        samples.push(HissSample3 {
            penetration_m: [0.0, 0.0, x],
            velocity_m_per_s: [0.0; 3],
            env_force_n: [0.0, 0.0, f_e],
        });
    }
    let mut forces = vec![f64::NAN; 3 * samples.len()];
    let st = unsafe { hiss_multi_axis_step_block(m, samples.as_ptr(), forces.as_mut_ptr(), samples.len()) };
    assert_eq!(st, HissStatus::Ok);
    assert!(want.iter().filter(|f| **f > 0.0).count() > 100);
    for (f, w) in forces.chunks(3).zip(&want) {
        assert_eq!(f, [0.0, 0.0, *w]);
    }
    let mut d = [std::mem::MaybeUninit::<HissDiagnostics>::uninit(); 3];
    assert_eq!(
        unsafe { hiss_multi_axis_diagnostics(m, d.as_mut_ptr().cast()) },
        HissStatus::Ok
    );
    let d: [HissDiagnostics; 3] = d.map(|x| unsafe { x.assume_init() });
    assert!(!d[0].in_contact && !d[1].in_contact && d[2].in_contact);
    assert_eq!(unsafe { hiss_multi_axis_reset(m) }, HissStatus::Ok);
    unsafe {
        hiss_controller_destroy(one);
        hiss_multi_axis_destroy(m);
    }
}

#[test]
fn limits_match_spec_section_7() {
    let dev = HissDevice {
        mass_kg: 0.285,
        damping_ns_per_m: 0.739,
        coulomb_n: 0.243,
    };
    let none = HissCompensator {
        kind: HISS_COMPENSATOR_NONE,
        zero: 0.0,
        den_z: 0.0,
        den_1: 0.0,
    };
    let mut lim = std::mem::MaybeUninit::<HissLimits>::uninit();
    let st = unsafe { hiss_iss_limits(&dev, 0.002, &none, lim.as_mut_ptr(), ptr::null_mut(), 0) };
    assert_eq!(st, HissStatus::Ok);
    let lim = unsafe { lim.assume_init() };
    assert_eq!(lim.hprime_s, -0.001);
    assert!((lim.alpha_n_per_m - 452.80).abs() < 0.005 * 452.8);
    assert!((lim.condition2_limit_n_per_m - 454.0).abs() < 1e-9);
    assert!((lim.vc_limit_n_per_m - 739.0).abs() < 1e-9);
    for (k, g) in [(0.0, -3.37), (100.0, 195.3), (400.0, 759.5)] {
        let mut out = 0.0;
        let st =
            unsafe { hiss_rate_boundary(&dev, 0.002, &none, HISS_BOUNDARY_EXACT, k, &mut out, ptr::null_mut(), 0) };
        assert_eq!(st, HissStatus::Ok);
        assert!((out - g).abs() < 0.005 * g.abs(), "g({k}) = {out}");
    }
    // Beyond condition II there is no boundary: NaN.
    let mut out = 0.0;
    unsafe {
        hiss_rate_boundary(
            &dev,
            0.002,
            &none,
            HISS_BOUNDARY_EXACT,
            500.0,
            &mut out,
            ptr::null_mut(),
            0,
        )
    };
    assert!(out.is_nan());
    // The exact FOH inverse: H'(0) = 0, no α and no condition-II limit.
    let foh = HissCompensator {
        kind: HISS_COMPENSATOR_EXACT_FOH,
        ..none
    };
    let mut lim = std::mem::MaybeUninit::<HissLimits>::uninit();
    unsafe { hiss_iss_limits(&dev, 0.002, &foh, lim.as_mut_ptr(), ptr::null_mut(), 0) };
    let lim = unsafe { lim.assume_init() };
    assert!(lim.hprime_s.abs() < 1e-17);
    assert_eq!(lim.alpha_n_per_m, f64::INFINITY);
    assert_eq!(lim.condition2_limit_n_per_m, f64::INFINITY);
    // 1 kg with 0.5 N·s/m: condition II (b_d − m_d + H'(0)k > 0, eq 22) holds for no k,
    // so nothing is certified, which must not read as the FOH loop's "no limit".
    let weak = HissDevice {
        mass_kg: 1.0,
        damping_ns_per_m: 0.5,
        coulomb_n: 0.0,
    };
    for comp in [none, foh] {
        let mut lim = std::mem::MaybeUninit::<HissLimits>::uninit();
        let st = unsafe { hiss_iss_limits(&weak, 0.002, &comp, lim.as_mut_ptr(), ptr::null_mut(), 0) };
        assert_eq!(st, HissStatus::Ok);
        let lim = unsafe { lim.assume_init() };
        assert!(
            lim.alpha_n_per_m == 0.0 && lim.condition2_limit_n_per_m == 0.0,
            "{lim:?}"
        );
    }
    // Bad period.
    let mut err = [0 as std::ffi::c_char; 128];
    let mut lim = std::mem::MaybeUninit::<HissLimits>::uninit();
    let st = unsafe { hiss_iss_limits(&dev, 0.0, &none, lim.as_mut_ptr(), err.as_mut_ptr(), err.len()) };
    assert_eq!(st, HissStatus::InvalidArgument);
    assert!(unsafe { CStr::from_ptr(err.as_ptr()) }
        .to_str()
        .unwrap()
        .contains("period_s"));
}

#[test]
fn status_names_are_static_strings() {
    assert_eq!(
        unsafe { CStr::from_ptr(hiss_status_name(HissStatus::InvalidHandle as i32)) },
        c"invalid handle"
    );
    assert_eq!(unsafe { CStr::from_ptr(hiss_active_limit_name(42)) }, c"unknown");
    assert_eq!(
        unsafe { CStr::from_ptr(hiss_version()) }.to_str().unwrap(),
        env!("CARGO_PKG_VERSION")
    );
}

#[test]
fn delay_and_ladder_options_reach_the_controller() {
    // C1 with one sample of delay caps at α of H'(0) = −3T/2 (about 150 N/m, not 452.8).
    let mut s = spec(c"c1");
    s.delay_samples = 1;
    let h = new(&s).unwrap();
    let mut f = 0.0;
    for _ in 0..3000 {
        let sample = HissSample {
            position_m: 0.002,
            env_force_n: 4.0,
            velocity_m_per_s: 0.0,
        };
        assert_eq!(unsafe { hiss_controller_step(h, &sample, &mut f) }, HissStatus::Ok);
    }
    let k = f / 0.002;
    assert!((149.0..151.0).contains(&k), "{k}");
    unsafe { hiss_controller_destroy(h) };
    // Beyond the certified delay: refused, naming the field.
    s.delay_samples = 5;
    let (st, msg) = new(&s).unwrap_err();
    assert_eq!(st, HissStatus::InvalidArgument);
    assert!(msg.contains("delay_samples"), "{msg}");
    // C4 with a model tolerance outside [0, 0.5): refused.
    let mut s = spec(c"c4");
    s.model_tolerance = 0.7;
    let (_, msg) = new(&s).unwrap_err();
    assert!(msg.contains("model_tolerance"), "{msg}");
}

/// The options the CLI and Python set beyond the paper's defaults (`--rate-start`,
/// `--fba-damping-scale`, `--tdpa-variant`, `--cap-margin`, `--boundary printed`) reach
/// the controller: each C controller renders a press to the bit as the library's of the
/// same spec, and differs from the default one, so the field is read.
#[test]
fn every_controller_option_of_the_spec_reaches_the_controller() {
    use haptic_iss_core::controllers::{AnyController, ControllerKind, ControllerSpec, RateStart, TdpaVariant};
    use haptic_iss_core::{Controller, RateBoundaryForm, Sample};
    // In 40 mm (k_dis up to 1000 N/m, above the caps) and out over 4 s at 2 ms, with its
    // velocity (TDPA's observer needs one).
    let press = |n: usize| {
        let w = std::f64::consts::PI / 2.0;
        let t = n as f64 * 0.002;
        let (x, v) = (0.04 * (w * t).sin() - 0.001, 0.04 * w * (w * t).cos());
        (x, v, if x > 0.0 { 5000.0 * x.powf(1.5) } else { 0.0 })
    };
    let run_c = |s: &HissControllerSpec| -> Vec<u64> {
        let h = new(s).unwrap();
        let out = (0..2000)
            .map(|n| {
                let (x, v, f_e) = press(n);
                let sample = HissSample {
                    position_m: x,
                    velocity_m_per_s: v,
                    env_force_n: f_e,
                };
                let mut f = f64::NAN;
                assert_eq!(unsafe { hiss_controller_step(h, &sample, &mut f) }, HissStatus::Ok);
                f.to_bits()
            })
            .collect();
        unsafe { hiss_controller_destroy(h) };
        out
    };
    let run_lib = |s: &ControllerSpec| -> Vec<u64> {
        let mut c = AnyController::from_spec(s).unwrap();
        (0..2000)
            .map(|n| {
                let (x, v, f_e) = press(n);
                c.step(&Sample::new(x, f_e).with_velocity(v)).to_bits()
            })
            .collect()
    };
    type Set = fn(&mut HissControllerSpec, &mut ControllerSpec);
    let cases: [(&CStr, ControllerKind, Set); 5] = [
        (c"c1", ControllerKind::C1, |c, l| {
            c.rate_start = HISS_RATE_START_FIRST_CONTACT;
            l.rate_start = RateStart::FirstContact;
        }),
        (c"fba", ControllerKind::Fba, |c, l| {
            c.fba_damping_scale = 1.0;
            l.fba_damping_scale = 1.0;
        }),
        (c"tdpa", ControllerKind::Tdpa, |c, l| {
            c.tdpa_variant = HISS_TDPA_HELD_FORCE;
            l.tdpa_variant = TdpaVariant::HeldForce;
        }),
        (c"c4", ControllerKind::C4, |c, l| {
            c.cap_margin = 0.3;
            l.ladder.cap_margin = 0.3;
        }),
        (c"c1", ControllerKind::C1, |c, l| {
            c.boundary_form = HISS_BOUNDARY_PRINTED;
            l.boundary_form = RateBoundaryForm::Printed;
        }),
    ];
    for (name, kind, set) in cases {
        let (mut c, mut l) = (spec(name), ControllerSpec::paper(kind));
        let default = run_c(&c);
        set(&mut c, &mut l);
        let got = run_c(&c);
        assert!(got == run_lib(&l), "{name:?}: C and the library differ");
        assert!(got != default, "{name:?}: the option changed nothing");
    }
    // Bad values are refused, naming the field and what was expected.
    let refused = |set: fn(&mut HissControllerSpec), kind: &CStr, field: &str| {
        let mut s = spec(kind);
        set(&mut s);
        let (st, msg) = new(&s).unwrap_err();
        assert_eq!(st, HissStatus::InvalidArgument, "{msg}");
        assert!(msg.contains(field), "{msg}");
    };
    refused(|s| s.rate_start = 7, c"c1", "rate_start = 7 is invalid");
    refused(|s| s.tdpa_variant = -1, c"tdpa", "tdpa_variant = -1 is invalid");
    refused(|s| s.fba_damping_scale = 1.5, c"fba", "1.5");
    refused(|s| s.cap_margin = 1.0, c"c4", "cap_margin");
    // The printed boundary of another device is refused, for a controller and for g(k).
    refused(
        |s| {
            s.boundary_form = HISS_BOUNDARY_PRINTED;
            s.device.mass_kg = 0.3;
        },
        c"c1",
        "mass_kg",
    );
    let dev = HissDevice {
        mass_kg: 0.3,
        damping_ns_per_m: 0.739,
        coulomb_n: 0.243,
    };
    let none = HissCompensator {
        kind: HISS_COMPENSATOR_NONE,
        zero: 0.0,
        den_z: 0.0,
        den_1: 0.0,
    };
    let (mut g, mut err) = (0.0, [0 as std::ffi::c_char; 300]);
    let st = unsafe {
        hiss_rate_boundary(
            &dev,
            0.002,
            &none,
            HISS_BOUNDARY_PRINTED,
            100.0,
            &mut g,
            err.as_mut_ptr(),
            err.len(),
        )
    };
    let msg = unsafe { CStr::from_ptr(err.as_ptr()) }.to_str().unwrap();
    assert_eq!(st, HissStatus::InvalidArgument, "{msg}");
    assert!(msg.contains("mass_kg") && msg.contains("printed"), "{msg}");
}
