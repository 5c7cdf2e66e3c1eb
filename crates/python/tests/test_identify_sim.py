"""Identification on a synthetic chirp log, and closed-loop simulation of the paper's scenario."""

import numpy as np
import pytest

import haptic_iss as hi


def test_identify_recovers_the_device():
    log = hi.chirp_log(mass_kg=0.285, damping_ns_per_m=0.739, coulomb_n=0.243, duration_s=5.0)
    assert set(log) == {"time_s", "force_n", "position_m"}
    assert np.all(np.diff(log["time_s"]) > 0)
    # 0.1-30 Hz at 1.5 N (paper section V): the true parameters are known here.
    r = hi.identify(log["time_s"], log["force_n"], log["position_m"])
    assert r["mass_kg"] == pytest.approx(0.285, rel=0.03)
    assert r["damping_ns_per_m"] == pytest.approx(0.739, rel=0.10)
    assert r["coulomb_n"] == pytest.approx(0.243, rel=0.15)
    assert r["method"] == "equation-error"
    assert r["sampling"]["period_s"] == pytest.approx(0.001)


def test_identify_rejects_bad_logs():
    with pytest.raises(ValueError):
        hi.identify([0.0, 0.001], [0.0, 1.0], [0.0])
    with pytest.raises(ValueError, match="amplitude_n"):
        hi.chirp_log(amplitude_n=-1.0)
    # Arrays are not files: a bad sample is named by its index, not by a CSV line.
    log = hi.chirp_log(duration_s=2.0)
    f = np.array(log["force_n"])
    f[17] = np.nan
    with pytest.raises(ValueError, match=r"^force_n\[17\]: NaN is not finite"):
        hi.identify(log["time_s"], f, log["position_m"])
    t = np.array(log["time_s"])
    t[300] = t[299]
    with pytest.raises(ValueError, match=r"^time_s\[300\]: time .* does not increase"):
        hi.identify(t, log["force_n"], log["position_m"])


def test_paper_scenario_ordering():
    assert "paper" in hi.scenarios()
    runs = {k: hi.simulate(k, "paper", record=(k == "c2")) for k in ["vc", "c1", "c2"]}
    rmse = {k: r["metrics"]["force_rmse_n"] for k, r in runs.items()}
    # Table 4 of the paper (section V): C2 < C1 < VC in force RMSE.
    assert rmse["c2"] < rmse["c1"] < rmse["vc"], rmse
    for r in runs.values():
        assert r["metrics"]["verdict"] in ("stable", "unstable", "diverged")
    tr = runs["c2"]["trace"]
    n = runs["c2"]["metrics"]["samples"]
    assert len(tr["t_s"]) == n
    np.testing.assert_allclose(np.diff(tr["t_s"]), 0.002, rtol=1e-6)
    assert runs["vc"]["trace"] == {}


def test_simulate_errors():
    with pytest.raises(ValueError, match="scenario"):
        hi.simulate("c2", "nope")
    with pytest.raises(ValueError, match="kind"):
        hi.simulate("c9")


def test_chirp_log_force_noise_has_chirps_name():
    # The log records the commanded chirp A·sin(2π(f0·t + (f1 − f0)·t²/(2D))); the
    # noise is a force disturbance on the device, so it shows in the positions only.
    quiet = hi.chirp_log(duration_s=2.0, force_noise_n=0.0, encoder_resolution_m=0.0)
    t = quiet["time_s"]
    want = 1.5 * np.sin(2 * np.pi * (0.1 * t + 29.9 * t**2 / (2 * 2.0)))
    np.testing.assert_allclose(quiet["force_n"], want, atol=1e-12)
    # The older name is the same setting; the default is 10 mN of noise.
    older = hi.chirp_log(duration_s=2.0, force_std_n=0.0, encoder_resolution_m=0.0)
    np.testing.assert_array_equal(older["position_m"], quiet["position_m"])
    noisy = hi.chirp_log(duration_s=2.0, encoder_resolution_m=0.0)
    given = hi.chirp_log(duration_s=2.0, force_noise_n=0.01, encoder_resolution_m=0.0)
    np.testing.assert_array_equal(noisy["position_m"], given["position_m"])
    assert np.max(np.abs(noisy["position_m"] - quiet["position_m"])) > 0
    with pytest.raises(ValueError, match="force_noise_n and force_std_n are one setting"):
        hi.chirp_log(force_noise_n=0.0, force_std_n=0.0)
