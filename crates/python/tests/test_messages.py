"""Bad arguments are refused with a message naming the keyword the caller used, and an
option that a function would not use is refused rather than ignored."""
import math

import pytest

import haptic_iss as hi


def test_controller_options_of_the_wrong_type_name_the_option():
    with pytest.raises(TypeError, match="^mass_kg: "):
        hi.Controller("c2", mass_kg="x")
    with pytest.raises(TypeError, match="^delay_samples: "):
        hi.Controller("c2", delay_samples=1.5)
    with pytest.raises(ValueError, match="^environment_params: .*stiffness"):
        hi.Controller("c2", environment_params=[math.nan, 1.0, 1.5])


def test_unknown_controller_lists_the_kinds():
    with pytest.raises(ValueError, match="'zz' is unknown, expected one of passthrough, .*c4-foh"):
        hi.Loop(controller="zz")


def test_chirp_refuses_device_options_without_a_simulated_device():
    for option in ("mass_kg", "damping_ns_per_m", "coulomb_n"):
        with pytest.raises(ValueError, match="simulate_device=True"):
            hi.chirp(**{option: 0.3})


def test_noise_and_highpass_messages_use_the_keywords():
    with pytest.raises(ValueError, match="^force_noise_n = NaN"):
        hi.chirp_log(force_noise_n=math.nan)
    with pytest.raises(ValueError, match="^force_std_n = NaN"):
        hi.chirp_log(force_std_n=math.nan)
    log = hi.chirp_log(duration_s=2.0)
    with pytest.raises(ValueError, match="^highpass_hz = -1"):
        hi.identify(log["time_s"], log["force_n"], log["position_m"], method="output-error", highpass_hz=-1.0)


def test_chirp_log_has_the_chirps_default_length():
    # chirp() and chirp_log() share the excitation's defaults: 20 s at 1 kHz.
    assert len(hi.chirp_log()["time_s"]) == hi.chirp()["samples"] == 20_000


def test_max_stable_stiffness_refuses_another_loops_options():
    with pytest.raises(ValueError, match="vc_stiffness_n_per_m is an option of loop_kind = 'vc'"):
        hi.max_stable_stiffness("c2", vc_stiffness_n_per_m=100.0)
    with pytest.raises(ValueError, match="compensator is an option of loop_kind = 'c2'"):
        hi.max_stable_stiffness("passthrough", compensator="foh-rounded")
    with pytest.raises(ValueError, match="^vc_stiffness_n_per_m = -1"):
        hi.max_stable_stiffness("vc", vc_stiffness_n_per_m=-1.0)
    # Below 1e-6 N/m the search underflowed to "nothing stable" (0.0) for a soft coupling.
    with pytest.raises(ValueError, match="^vc_stiffness_n_per_m = 1e-300 is invalid, expected a stiffness from 1e-6"):
        hi.max_stable_stiffness("vc", vc_stiffness_n_per_m=1e-300)
    # c2's compensator defaults to the FOH inverse, as before.
    assert hi.max_stable_stiffness("c2") == hi.max_stable_stiffness("c2", compensator="foh")


def test_region_refuses_negative_stiffness_as_rate_boundary_does():
    for f in (lambda: hi.region([-5.0], [1.0]), lambda: hi.rate_boundary([-5.0])):
        with pytest.raises(ValueError, match="stiffness_n_per_m = -5 is invalid"):
            f()


def test_region_refuses_a_grid_beyond_the_clis_and_prints_values_short():
    # A 1e5 x 1e5 grid asked for 80 GB and aborted the interpreter.
    big = [float(i) for i in range(100_000)]
    with pytest.raises(ValueError, match=r"100000 × 100000 points is invalid, expected at most 16000000 cells"):
        hi.region(big, big)
    for f in (lambda: hi.region([-1e300], [1.0]), lambda: hi.rate_boundary([-1e300])):
        with pytest.raises(ValueError, match="stiffness_n_per_m = -1e300 is invalid"):
            f()


def test_the_keyword_given_is_the_one_named(tmp_path):
    with pytest.raises(ValueError, match="^force_noise_n = NaN is invalid"):
        hi.chirp(duration_s=2.0, simulate_device=True, force_noise_n=math.nan, out=str(tmp_path / "c.csv"))
    # A rate whose period is out of range is named as the rate (was "period_s: got 1e-300").
    for rate in (1e300, 5e-324):
        with pytest.raises(ValueError, match="rate_hz"):
            hi.Loop(rate_hz=rate)


def test_set_environment_names_its_keywords():
    loop = hi.Loop(device="sim", duration_s=0.05)
    loop.start()
    try:
        for kwargs, keyword in (
            ({"stiffness": -1.0}, "stiffness"),
            ({"damping": math.nan}, "damping"),
            ({"kind": "hunt-crossley", "exponent": 0.0}, "exponent"),
            ({"position_m": math.inf}, "position_m"),
        ):
            with pytest.raises(ValueError, match=f"^{keyword} = "):
                loop.set_environment(**kwargs)
    finally:
        loop.stop()


def test_options_of_another_method_or_device_are_refused():
    log = hi.chirp_log(duration_s=2.0)
    with pytest.raises(ValueError, match="^highpass_hz = 0.5 is invalid, expected no high-pass with the equation-error fit"):
        hi.identify(log["time_s"], log["force_n"], log["position_m"], highpass_hz=0.5)
    for option in ("stale_periods", "timeout_s"):
        with pytest.raises(ValueError, match=f"{option} is invalid with device = 'sim'"):
            hi.Loop(device="sim", **{option: 3.0})


def test_faults_takes_the_walls_as_sweep_does():
    # stiffness_n_per_m, as in sweep() and `faults --stiffness-n-per-m`; stiffness is the
    # older name of the same setting.
    new = hi.faults(["c1"], stiffness_n_per_m=[5000.0], duration_s=1.0)
    old = hi.faults(["c1"], stiffness=[5000.0], duration_s=1.0)
    assert new["stiffnesses"] == old["stiffnesses"] == [5000.0]
    assert new["rows"] == old["rows"]
    with pytest.raises(ValueError, match="one setting"):
        hi.faults(["c1"], stiffness_n_per_m=[5000.0], stiffness=[5000.0], duration_s=1.0)


def test_an_empty_list_is_refused_not_read_as_the_default():
    # None takes the default (every controller, the default walls); [] asks for nothing,
    # which used to run the defaults silently.
    for call, field in (
        (lambda: hi.sweep([]), "controllers"),
        (lambda: hi.faults([]), "controllers"),
        (lambda: hi.sweep(["c1"], stiffness_n_per_m=[]), "stiffness_n_per_m"),
        (lambda: hi.faults(["c1"], stiffness_n_per_m=[]), "stiffness_n_per_m"),
    ):
        with pytest.raises(ValueError, match=f"^{field} = \\[\\] is empty, expected at least one"):
            call()
