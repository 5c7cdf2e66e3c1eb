"""ISS limits and regions against the values re-derived from Table 1, closed forms, and the CLI."""

import json
import math
import subprocess

import numpy as np
import pytest

import haptic_iss as hi

M, B = 0.285, 0.739


def test_spec_section_7_reference_values():
    r = hi.limits()
    assert r["condition2_limit_n_per_m"] == pytest.approx(2 * (B - M) / 0.002, rel=1e-12)
    assert r["alpha_n_per_m"] == pytest.approx(452.80, rel=5e-3)
    assert r["vc_limit_n_per_m"] == pytest.approx(2 * B / 0.002, rel=1e-12)
    assert r["hprime_s"] == pytest.approx(-0.001, rel=1e-12)
    want = [-3.37, 195.3, 392.9, 587.0, 759.5]
    got = [p["max_rate_n_per_m_s"] for p in r["rate_boundary"]]
    assert got == pytest.approx(want, rel=5e-3)


def test_exact_foh_boundary_closed_form():
    # H'(0) = 0: A = b - m and h(k) = 2k - 1 - (1 + m^2)/(b - m) exactly (eq 37).
    k = np.array([0.0, 1000.0, 15000.0])
    h = hi.rate_boundary(k, compensator="foh")
    np.testing.assert_allclose(h, 2 * k - 1 - (1 + M**2) / (B - M), rtol=1e-12)
    r = hi.limits(compensator="foh")
    assert r["alpha_n_per_m"] == "unbounded"
    assert r["condition2_limit_n_per_m"] == "unbounded"
    reg = hi.region(k, np.array([0.0]), compensator="foh")
    assert reg["alpha_n_per_m"] == "unbounded" and reg["condition2_limit_n_per_m"] == "unbounded"


def test_nothing_certified_is_not_no_limit():
    # 1 kg with 0.5 N*s/m: condition II, b_d - m_d + H'(0) k > 0 (eq 22), holds for no k,
    # with or without the FOH inverse (H'(0) = 0): None, never "unbounded".
    weak = dict(mass_kg=1.0, damping_ns_per_m=0.5, coulomb_n=0.0)
    for comp in ("none", "foh"):
        reg = hi.region(np.array([100.0]), np.array([0.0]), compensator=comp, **weak)
        assert reg["alpha_n_per_m"] is None and reg["condition2_limit_n_per_m"] is None, comp
        assert not reg["iss"].any()
        lim = hi.limits(compensator=comp, **weak)
        assert lim["alpha_n_per_m"] is None and lim["condition2_limit_n_per_m"] is None, comp
    iss_alpha = [c for c in hi.budget(**weak)["criteria"] if c["criterion"] == "iss-alpha"]
    assert iss_alpha[0]["max_stiffness_n_per_m"] == 0.0


def test_rounded_compensator_hprime_and_condition2():
    # docs/ERRATA.md item 3: C'(1) = (0.30 + 0.57*0.13)/0.87^2, H'(0) = T (C'(1) - 1/2) = -5.75e-3 T.
    hprime = 0.002 * ((0.30 + 0.57 * 0.13) / 0.87**2 - 0.5)
    r = hi.limits(compensator="foh-rounded")
    assert r["hprime_s"] == pytest.approx(hprime, rel=1e-12)
    assert r["condition2_limit_n_per_m"] == pytest.approx((B - M) / abs(hprime), rel=1e-9)
    custom = hi.limits(compensator="custom", compensator_coefficients=(0.13, 0.57, 0.30))
    assert custom["hprime_s"] == r["hprime_s"]


def test_no_boundary_beyond_condition_two_is_nan():
    g = hi.rate_boundary(np.array([100.0, 500.0]))
    assert math.isfinite(g[0]) and math.isnan(g[1])


def test_region_grid_matches_alpha():
    r = hi.limits()
    alpha = r["alpha_n_per_m"]
    k = np.array([alpha - 1.0, alpha + 1.0, 100.0, 100.0])
    rate = np.array([0.0, 190.0, 200.0])
    reg = hi.region(k, rate)
    assert reg["iss"].shape == (3, 4) and reg["iss"].dtype == bool
    assert reg["iss"][0, 0] and not reg["iss"][0, 1]
    # g(100) = 195.3: a rate of 190 is inside, 200 outside.
    assert reg["iss"][1, 2] and not reg["iss"][2, 3]
    # Condition II is A = b_eff - m = b - T/2 k - m, independent of the rate.
    np.testing.assert_allclose(reg["ii"][:, 2], B - 0.001 * 100.0 - M, rtol=1e-12)


@pytest.mark.parametrize(
    "kwargs",
    [{}, {"mass_kg": 0.1, "damping_ns_per_m": 2.0, "coulomb_n": 0.0}],
)
def test_bad_values_name_the_parameter(kwargs):
    with pytest.raises(ValueError, match="mass_kg"):
        hi.limits(**{**kwargs, "mass_kg": -1.0})
    with pytest.raises(ValueError, match="period_s"):
        hi.limits(**{**kwargs, "period_s": 0.0})
    with pytest.raises(ValueError, match="compensator"):
        hi.limits(compensator="pade")
    with pytest.raises(ValueError, match="stiffness"):
        hi.limits(stiffness_n_per_m=[float("nan")])


CLI_CASES = [
    ([], {}),
    (["--compensator", "foh-rounded"], {"compensator": "foh-rounded"}),
    (["--compensator", "foh"], {"compensator": "foh"}),
    (
        ["--mass-kg", "0.1", "--damping-ns-per-m", "2.5", "--coulomb-n", "0.1", "--period-s", "0.001",
         "--stiffness", "0", "--stiffness", "1234.5", "--stiffness", "5000", "--boundary", "linearised"],
        {"mass_kg": 0.1, "damping_ns_per_m": 2.5, "coulomb_n": 0.1, "period_s": 0.001,
         "stiffness_n_per_m": [0.0, 1234.5, 5000.0], "boundary": "linearised"},
    ),
]


CLI_CASES += [
    (["--certificate", "weighted"], {"certificate": "weighted"}),
    (["--certificate", "weighted", "--lambda-per-s", "1.5", "--delay-samples", "1"],
     {"certificate": "weighted", "lambda_per_s": 1.5, "delay_samples": 1}),
    (["--delay-samples", "2", "--compensator", "foh"], {"delay_samples": 2, "compensator": "foh"}),
    (["--certificate", "sampled", "--compensator", "foh", "--delay-samples", "1", "--stiffness-n-per-m", "100,300"],
     {"certificate": "sampled", "compensator": "foh", "delay_samples": 1, "stiffness_n_per_m": [100.0, 300.0]}),
]


def cli_json(cli, *args):
    return json.loads(subprocess.run([cli, *args, "--json"], check=True, capture_output=True, text=True).stdout)


@pytest.mark.parametrize("flags,kwargs", CLI_CASES)
def test_agrees_with_cli(cli, flags, kwargs):
    # The same record, key for key (JSON round-trips f64 exactly).
    assert hi.limits(**kwargs) == cli_json(cli, "limits", *flags)


ZWIDTH_CASES = [
    ([], {}),
    (["--controller", "c2", "--compensator", "foh", "--delay-samples", "1"],
     {"controller": "c2", "compensator": "foh", "delay_samples": 1}),
    (["--controller", "vc", "--mass-kg", "0.1", "--damping-ns-per-m", "2", "--period-s", "0.001"],
     {"controller": "vc", "mass_kg": 0.1, "damping_ns_per_m": 2.0, "coulomb_n": 0.0, "period_s": 0.001}),
    (["--controller", "c3", "--wall-damping-ns-per-m", "0.5", "--velocity-filter-hz", "100"],
     {"controller": "c3", "wall_damping_ns_per_m": 0.5, "velocity_filter_hz": 100.0}),
    (["--controller", "c4-foh", "--compensator", "foh-rounded"], {"controller": "c4-foh", "compensator": "foh-rounded"}),
]


@pytest.mark.parametrize("flags,kwargs", ZWIDTH_CASES)
def test_zwidth_agrees_with_cli(cli, flags, kwargs):
    assert hi.zwidth(**kwargs) == cli_json(cli, "zwidth", *flags)


def test_the_issue_line_and_refusals():
    w = hi.limits(certificate="weighted")
    assert w["static_limit_n_per_m"] == pytest.approx(2 * B / 0.002, rel=1e-12)
    z = hi.zwidth(controller="c2", compensator="foh", delay_samples=1)
    assert z["schema_version"] == 1 and z["compensator"] == "foh"
    # The VC stiffness is derived from the device, as the CLI does: 0.995 * 2 b_d / T.
    v = hi.zwidth(controller="vc", damping_ns_per_m=2.0, mass_kg=0.1, period_s=0.001)
    assert v["vc_stiffness_n_per_m"] == pytest.approx(0.995 * 2 * 2.0 / 0.001, rel=1e-12)
    with pytest.raises(ValueError, match="compensator"):
        hi.zwidth(controller="c1", compensator="foh")
    with pytest.raises(ValueError, match="delay_samples"):
        hi.limits(delay_samples=5)
    with pytest.raises(ValueError, match="lambda_per_s"):
        hi.limits(lambda_per_s=1.0)


def test_printed_boundary_only_on_the_papers_loop():
    # Eqs 41/42 as printed are the Omega.7's at 2 ms: taken there, refused elsewhere.
    assert hi.limits(boundary="printed")["rate_boundary"]
    assert hi.limits(boundary="printed", compensator="foh")["rate_boundary"]
    with pytest.raises(ValueError, match="mass_kg"):
        hi.limits(boundary="printed", mass_kg=1.0)
    with pytest.raises(ValueError, match="period_s"):
        hi.rate_boundary(np.array([100.0]), boundary="printed", period_s=0.001)
    with pytest.raises(ValueError, match="period_s"):
        hi.Controller("c2", boundary="printed", period_s=0.001)
    with pytest.raises(ValueError, match="delay_samples = 1"):
        hi.Controller("c1", boundary="printed", delay_samples=1)
    with pytest.raises(ValueError, match="delay_samples = 1"):
        hi.rate_boundary([100.0], boundary="printed", delay_samples=1)


@pytest.mark.parametrize("k", [math.nan, -100.0, math.inf])
def test_bad_stiffnesses_are_refused_by_every_route(k):
    with pytest.raises(ValueError, match="stiffness_n_per_m"):
        hi.rate_boundary(np.array([100.0, k]))
    with pytest.raises(ValueError, match="stiffness_n_per_m"):
        hi.sampled_certificate(stiffness_n_per_m=[100.0, k])
    with pytest.raises(ValueError, match="stiffness_n_per_m"):
        hi.limits(certificate="sampled", stiffness_n_per_m=[100.0, k])


@pytest.mark.parametrize(
    "call",
    [
        lambda: hi.limits(delay_samples=-1),
        lambda: hi.zwidth(delay_samples=-1),
        lambda: hi.budget(delay_samples=-1),
        lambda: hi.Controller("c2", delay_samples=-1),
        lambda: hi.sweep(delay_samples=-1),
    ],
)
def test_a_negative_count_is_a_value_error_naming_it(call):
    with pytest.raises(ValueError, match="delay_samples = -1 is invalid"):
        call()


def test_region_and_rate_boundary_take_the_delay_as_limits_does():
    ks = np.array([10.0, 50.0, 100.0])
    lim = hi.limits(delay_samples=2, stiffness_n_per_m=list(ks))
    g = hi.rate_boundary(ks, delay_samples=2)
    want = [r["max_rate_n_per_m_s"] for r in lim["rate_boundary"]]
    assert [None if math.isnan(x) else x for x in g] == want
    r = hi.region(ks, np.array([0.0, 10.0]), delay_samples=2)
    assert r["alpha_n_per_m"] == lim["alpha_n_per_m"]
    assert r["hprime_s"] == pytest.approx(-0.5 * 0.002 - 2 * 0.002, rel=1e-15)
    with pytest.raises(ValueError, match="delay_samples = 5"):
        hi.region(ks, np.array([0.0]), delay_samples=5)


def test_arrays_may_be_lists_or_of_another_number_type():
    want = hi.rate_boundary(np.array([100.0, 200.0]))
    for given in ([100.0, 200.0], [100, 200], np.array([100, 200]), np.array([100.0, 200.0], dtype=np.float32)):
        assert list(hi.rate_boundary(given)) == list(want)
    with pytest.raises(TypeError, match=r"stiffness_n_per_m': got an array of shape \(2, 2\), expected a 1-d"):
        hi.rate_boundary(np.zeros((2, 2)))
    with pytest.raises(TypeError, match=r"stiffness_n_per_m': got an array of shape \(\), expected a 1-d"):
        hi.rate_boundary(100.0)
    with pytest.raises(TypeError, match=r"stiffness_n_per_m': expected a 1-d array .*could not convert string"):
        hi.rate_boundary(["stiff"])
    axes = hi.MultiAxis("c2")
    with pytest.raises(TypeError, match=r"penetration_m': got an array of shape \(3,\), expected a 2-d"):
        axes.replay(np.zeros(3), np.zeros(3))


def test_seeds_out_of_range_name_the_seed():
    for call in (
        lambda s: hi.chirp_log(duration_s=1.0, seed=s),
        lambda s: hi.chirp(simulate_device=True, duration_s=1.0, seed=s),
        lambda s: hi.simulate("passthrough", "paper", seed=s),
    ):
        for bad in (-1, 2**64, -(2**200), 2**200):
            with pytest.raises(ValueError, match=f"seed = {bad} is invalid, expected an integer from 0 to 2\\*\\*64 - 1"):
                call(bad)
    with pytest.raises(TypeError, match="seed"):
        hi.chirp_log(duration_s=1.0, seed=1.5)
    # The whole range of the generator's seed is accepted, and the seed is used.
    top = hi.chirp_log(duration_s=1.0, seed=2**64 - 1)["position_m"]
    assert not np.array_equal(top, hi.chirp_log(duration_s=1.0, seed=1)["position_m"])


def test_a_normalization_without_the_sampled_certificate_is_refused():
    with pytest.raises(ValueError, match="normalization"):
        hi.limits(normalization="energy")
    assert hi.limits(certificate="sampled", normalization="energy")["normalization"] == "energy"


def test_iss_limits_of_zwidth_only_within_the_certified_delay():
    four, five = hi.zwidth(controller="c1", delay_samples=4), hi.zwidth(controller="c1", delay_samples=5)
    assert four["iss_alpha_n_per_m"] > 0 and five["iss_alpha_n_per_m"] is None
    assert 0 < five["max_stiffness_n_per_m"] < four["max_stiffness_n_per_m"]
    names = [c["criterion"] for c in hi.budget(delay_samples=5)["criteria"]]
    assert "exact-zwidth" in names and "iss-alpha" not in names


def test_sampled_certificate_static_limit_is_the_exact_zwidth():
    # The loop's exact Z-width without and with one sample of delay: 739.64 and 246.69 N/m.
    for delay, zw in ((0, 739.64), (1, 246.69)):
        r = hi.sampled_certificate(delay_samples=delay)
        assert r["static_limit_n_per_m"] == pytest.approx(zw, abs=0.01)
        assert r["static_limit_n_per_m"] <= r["zwidth_n_per_m"]
        assert r["static_limit_n_per_m"] >= 0.995 * r["zwidth_n_per_m"]
        for p in r["rate_boundary"]:
            assert p["min_rate_n_per_m_s"] < 0.0 <= p["max_rate_n_per_m_s"]
    beyond = hi.sampled_certificate(stiffness_n_per_m=[800.0])["rate_boundary"][0]
    assert beyond["max_rate_n_per_m_s"] is None and beyond["min_rate_n_per_m_s"] is None
    with pytest.raises(ValueError, match="delay_samples"):
        hi.sampled_certificate(delay_samples=5)
    with pytest.raises(ValueError, match="normalization"):
        hi.sampled_certificate(normalization="nope")


def test_sampled_certificate_matches_the_cli(cli):
    flags = ["--compensator", "foh", "--delay-samples", "1", "--stiffness", "100", "--stiffness", "300"]
    out = json.loads(
        subprocess.run([cli, "limits", "--certificate", "sampled", "--json", *flags], check=True, capture_output=True, text=True).stdout
    )
    py = hi.sampled_certificate(compensator="foh", delay_samples=1, stiffness_n_per_m=[100.0, 300.0])
    for key in ("schema_version", "certificate", "delay_samples", "normalization", "decrease", "static_limit_n_per_m", "zwidth_n_per_m", "period_s", "compensator"):
        assert py[key] == out[key], key
    assert py["rate_boundary"] == out["rate_boundary"]


def test_counts_out_of_range_name_the_count():
    for call, name in (
        (lambda n: hi.limits(delay_samples=n), "delay_samples"),
        (lambda n: hi.Controller("c1", delay_samples=n), "delay_samples"),
        (lambda n: hi.sweep(points=n), "points"),
    ):
        for bad in (-1, 2**70):
            with pytest.raises(ValueError, match=f"{name} = {bad} is invalid, expected a non-negative integer below 2\\*\\*64"):
                call(bad)
