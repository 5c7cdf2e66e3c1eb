"""c2d, Bode, hold Taylor coefficients and Z-width against closed forms (paper Table 2, docs/ERRATA.md item 3)."""

import json
import math
import subprocess

import numpy as np
import pytest

import haptic_iss as hi

T = 0.002
E = math.exp(-2.0)  # pole of the Pade model 1/(T/2 s + 1) is -2/T, so z = e^-2


def pade():
    return [1.0], [T / 2, 1.0]


def test_table2_discretizations():
    num, den = pade()
    zoh = hi.c2d(num, den, T, "zoh")
    np.testing.assert_allclose(zoh["den"], [1.0, -E], atol=1e-12)
    np.testing.assert_allclose(np.trim_zeros(zoh["num"], "f"), [1 - E], atol=1e-12)
    foh = hi.c2d(num, den, T, "foh")
    # ((1+E)/2 z + (1-3E)/2)/(z - E): 0.56767 z + 0.29700 (paper Table 2)
    np.testing.assert_allclose(foh["num"], [(1 + E) / 2, (1 - 3 * E) / 2], atol=1e-12)
    np.testing.assert_allclose(foh["den"], [1.0, -E], atol=1e-12)
    tustin = hi.c2d(num, den, T, "tustin")
    np.testing.assert_allclose(tustin["num"], [0.5, 0.5], atol=1e-12)
    np.testing.assert_allclose(tustin["den"], [1.0, 0.0], atol=1e-12)
    imp = hi.c2d(num, den, T, "impulse")
    np.testing.assert_allclose(np.trim_zeros(imp["num"], "b"), [2.0], atol=1e-12)
    assert tustin["method"] == "tustin" and foh["period_s"] == T


def test_c2d_is_the_clis_record_with_the_pade_model_by_default(cli):
    for method in ["zoh", "foh", "tustin", "impulse", "matched"]:
        mine = hi.c2d(method=method)
        out = subprocess.run([cli, "c2d", "--method", method, "--json"], check=True, capture_output=True, text=True)
        theirs = json.loads(out.stdout)
        assert mine == theirs, method
    assert hi.c2d(*pade(), T, "zoh") == hi.c2d(period_s=T)
    with pytest.raises(ValueError, match="num and den"):
        hi.c2d([1.0])


def test_bode_first_order_corner():
    # 1/(tau s + 1) at f = 1/(2 pi tau): -10 log10(2) dB and -45 degrees.
    num, den = pade()
    fc = 1.0 / (2 * math.pi * T / 2)
    b = hi.bode(num, den, np.array([0.0, fc]))
    np.testing.assert_allclose(b["magnitude_db"], [0.0, -10 * math.log10(2)], atol=1e-9)
    np.testing.assert_allclose(b["phase_deg"], [0.0, -45.0], atol=1e-9)
    # Discrete: the ZOH model at DC has gain 1.
    zoh = hi.c2d(num, den, T, "zoh")
    bz = hi.bode(list(zoh["num"]), list(zoh["den"]), np.array([0.0]), period_s=T)
    assert bz["magnitude_db"][0] == pytest.approx(0.0, abs=1e-9)


def test_hold_taylor_closed_forms():
    # No compensator: ZOH*sampler = 1 - sT/2 + s^2 T^2/6, so H'(0) = -T/2, H''(0) = T^2/3.
    t = hi.hold_taylor()
    assert t["dc_gain"] == pytest.approx(1.0)
    assert t["hprime_s"] == pytest.approx(-T / 2, rel=1e-12)
    assert t["hsecond_s2"] == pytest.approx(T**2 / 3, rel=1e-9)
    assert abs(hi.hold_taylor(compensator="foh")["hprime_s"]) < 1e-15
    rounded = hi.hold_taylor(compensator="foh-rounded")
    # Same H'(0) (per unit DC gain) as the ISS model uses (docs/ERRATA.md item 3: -5.75e-3 T).
    assert rounded["hprime_s"] / rounded["dc_gain"] == pytest.approx(
        hi.limits(compensator="foh-rounded")["hprime_s"], rel=1e-9
    )


def _zwidth_by_roots(m, b, t):
    """Largest k with the roots of (z-1)(z-E) + (k/b)(a1 z + a0) inside the unit circle:
    ZOH of 1/(s(m s + b)) in unity feedback with F = k x (tau = m/b, E = e^(-T/tau))."""
    tau = m / b
    e = math.exp(-t / tau)
    a1 = t - tau * (1 - e)
    a0 = tau * (1 - e) - t * e

    def stable(k):
        poly = np.array([1.0, -(1 + e), e]) + (k / b) * np.array([0.0, a1, a0])
        return np.max(np.abs(np.roots(poly))) < 1.0

    lo, hi_ = 1e-3, 1e6
    for _ in range(200):
        mid = 0.5 * (lo + hi_)
        lo, hi_ = (mid, hi_) if stable(mid) else (lo, mid)
    return lo


def test_zwidth_passthrough_matches_root_locus():
    k = hi.max_stable_stiffness("passthrough")
    assert k == pytest.approx(_zwidth_by_roots(0.285, 0.739, T), rel=1e-3)
    # Close to Colgate's 2 b_d / T = 739 N/m when T << m/b.
    assert k == pytest.approx(739.0, rel=0.05)
    k2 = hi.max_stable_stiffness("passthrough", mass_kg=1.0, damping_ns_per_m=5.0, period_s=0.001)
    assert k2 == pytest.approx(_zwidth_by_roots(1.0, 5.0, 0.001), rel=1e-3)
    with pytest.raises(ValueError, match="loop_kind"):
        hi.max_stable_stiffness("tdpa")


def test_zwidth_stable_to_the_cap_is_inf_as_zwidth_says_unbounded():
    # Passive virtual coupling (Colgate: k_vc < 2 b_d / T, eq 43) keeps the loop stable
    # for every wall stiffness: inf here, "unbounded" in zwidth()'s record.
    assert hi.max_stable_stiffness("vc") == math.inf
    assert hi.zwidth(controller="vc")["max_stiffness_n_per_m"] == "unbounded"


def test_bad_inputs():
    with pytest.raises(ValueError, match="method"):
        hi.c2d([1.0], [1.0, 1.0], T, "bilinear")
    with pytest.raises(ValueError, match="period"):
        hi.c2d([1.0], [1.0, 1.0], -1.0, "zoh")
    with pytest.raises(ValueError, match="frequency_hz"):
        hi.bode([1.0], [1.0, 1.0], np.array([-1.0]))


def test_design_compensator_table2_inverses():
    # FOH: C(z) = (z - E)/((1+E)/2 z + (1-3E)/2), causal, pole -(1-3E)/(1+E), H'(0) = 0.
    foh = hi.design_compensator(T, "foh")
    lead = (1 + E) / 2
    np.testing.assert_allclose(foh["num"], [1 / lead, -E / lead], atol=1e-12)
    np.testing.assert_allclose(foh["den"], [1.0, (1 - 3 * E) / (1 + E)], atol=1e-12)
    assert foh["causal"] and foh["stable"]
    assert foh["pole_radius"] == pytest.approx((1 - 3 * E) / (1 + E), rel=1e-12)
    assert abs(foh["hprime_s"]) < 1e-15 and foh["dc_gain"] == pytest.approx(1.0)
    # ZOH: inverse of (1-E)/(z-E) is (z-E)/(1-E): not causal.
    assert not hi.design_compensator(T, "zoh")["causal"]
    # Tustin: inverse of (z+1)/(2z) has its pole at z = -1: not strictly stable.
    tus = hi.design_compensator(T, "tustin")
    assert tus["pole_radius"] == pytest.approx(1.0) and not tus["stable"]


def test_bode_figures_are_the_cli_bode_and_the_hold_closed_form(cli, tmp_path):
    out = tmp_path / "bode"
    subprocess.run([cli, "bode", "--out", str(out)], check=True, capture_output=True)
    b = hi.bode_figures()
    want = json.loads((out / "bode_summary.json").read_text())
    assert {**b["summary"], "files": want["files"]} == want
    for fig, curves in (("fig6", b["fig6"]), ("fig8", b["fig8"])):
        csv = np.genfromtxt(out / f"{fig}_bode.csv", delimiter=",", names=True)
        cols = csv.dtype.names
        assert list(csv["frequency_hz"]) == list(curves[0]["frequency_hz"])
        for i, c in enumerate(curves):
            assert list(csv[cols[1 + 2 * i]]) == list(c["magnitude_db"]), (fig, c["name"])
            assert list(csv[cols[2 + 2 * i]]) == list(c["phase_deg"]), (fig, c["name"])
    # The sampler and ZOH: |sinc(wT/2)| and a delay of T/2 (paper Fig 6).
    exact = b["fig6"][0]
    f = exact["frequency_hz"]
    w_half = np.pi * f * T
    np.testing.assert_allclose(exact["magnitude_db"], 20 * np.log10(np.sin(w_half) / w_half), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(exact["phase_deg"], -180.0 * f * T, rtol=1e-12)
    # H'(0) of the plain hold is -T/2 (eq 4); the exact FOH inverse cancels it (Table 2).
    assert b["summary"]["hprime_s"] == pytest.approx(0.0, abs=1e-15)
    none = hi.bode_figures(compensator="none")["summary"]
    assert none["hprime_s"] == pytest.approx(-T / 2, rel=1e-12) and none["dc_gain"] == pytest.approx(1.0, rel=1e-15)


def test_bode_figures_of_user_coefficients_are_the_cli_c_num_c_den(cli, tmp_path):
    out = tmp_path / "bode"
    num, den = [1.0, -0.13], [0.57, 0.30]
    subprocess.run(
        [cli, "bode", "--c-num", "1,-0.13", "--c-den", "0.57,0.30", "--out", str(out)], check=True, capture_output=True
    )
    want = json.loads((out / "bode_summary.json").read_text())
    got = hi.bode_figures(c_num=num, c_den=den)["summary"]
    assert {**got, "files": want["files"]} == want and got["compensator"] == "user"
    with pytest.raises(ValueError, match="c_num and c_den"):
        hi.bode_figures(c_num=num)
    with pytest.raises(ValueError, match="period_s"):
        hi.bode_figures(period_s=0.0)


def test_bode_figures_takes_one_compensator():
    with pytest.raises(ValueError, match="compensator_coefficients is invalid with c_num and c_den"):
        hi.bode_figures(c_num=[1.0], c_den=[1.0], compensator="custom", compensator_coefficients=(0.1, 1.0, 0.0))
    with pytest.raises(ValueError, match="zoh"):
        hi.bode_figures(c_num=[1.0], c_den=[1.0], compensator="zoh")
