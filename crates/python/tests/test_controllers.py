"""Controllers: hand-computed steps, replay, errors, steady states in closed form."""

import math

import numpy as np
import pytest

import haptic_iss as hi


def test_kinds_include_the_paper_controllers():
    kinds = hi.controller_kinds()
    for k in ["passthrough", "vc", "c1", "c2"]:
        assert k in kinds
    for k in kinds:
        c = hi.Controller(k)
        assert c.name == k
        assert c.step(-0.001, 0.0) == 0.0  # out of contact: no force


def test_c1_first_contact_then_follows():
    # k_dis = 100 N/m at 1 mm. Step 1: k(n-1) = 0 and g(0) T < 0, so k_c = 0.
    # Step 2: max k = 100 + g(100) T = 100.39 > 100, so k_c = k_dis and F = 0.1 N.
    c = hi.Controller("c1")
    assert c.step(0.001, 0.1) == 0.0
    assert c.diagnostics()["active_limit"] == "rate"
    assert c.step(0.001, 0.1) == pytest.approx(0.1, rel=1e-12)
    d = c.diagnostics()
    assert d["displayed_stiffness_n_per_m"] == pytest.approx(100.0)
    assert d["active_limit"] == "none" and d["in_contact"]


def test_c1_caps_at_alpha():
    c = hi.Controller("c1")
    for _ in range(5):
        f = c.step(0.01, 10.0)  # k_dis = 1000 N/m > alpha
    alpha = hi.limits()["alpha_n_per_m"]
    assert f == pytest.approx(alpha * 0.01, rel=1e-12)


def test_c2_converges_to_the_environment_force():
    # C(z) has DC gain 1: a held contact renders F_e in the end.
    c = hi.Controller("c2", compensator="foh-rounded")
    n = 400
    out = c.replay(np.full(n, 0.004), np.full(n, 1.2))
    assert out["force_n"][-1] == pytest.approx(1.2, rel=1e-9)
    assert out["force_n"].shape == (n,) and out["in_contact"].all()


def test_vc_series_spring_on_linear_wall():
    # Proxy balance on a linear wall: F = k_vc k_e/(k_vc + k_e) x at rest.
    k_vc, k_e, x = 500.0, 2000.0, 0.003
    c = hi.Controller("vc", vc_stiffness_n_per_m=k_vc, environment="linear", environment_params=(k_e, 0.0))
    f = [c.step(x, k_e * x) for _ in range(50)][-1]
    assert f == pytest.approx(k_vc * k_e / (k_vc + k_e) * x, rel=1e-6)


def test_replay_equals_stepping_and_resets():
    t = np.arange(600) * 0.002
    x = 0.006 * np.sin(np.pi * t / t[-1]) - 0.001
    v = np.gradient(x, t)
    f_e = np.where(x > 0, 5000 * np.clip(x, 0, None) ** 1.5 * (1 + 0.02 * v), 0.0)
    for kind in hi.controller_kinds():
        c = hi.Controller(kind)
        stepped = np.array([c.step(xi, fi, vi) for xi, fi, vi in zip(x, f_e, v)])
        out = c.replay(x, f_e, v)  # resets first
        np.testing.assert_array_equal(out["force_n"], stepped)
        assert len(out["active_limit"]) == len(x)
        assert np.isfinite(out["force_n"]).all()


def test_nonfinite_input_holds_previous_force():
    c = hi.Controller("c1")
    c.step(0.001, 0.1)
    f = c.step(0.001, 0.1)
    assert c.step(math.nan, 0.1) == f
    assert c.diagnostics()["nonfinite_inputs"] == 1


def test_bad_options():
    with pytest.raises(ValueError, match="unknown"):
        hi.Controller("c9")
    with pytest.raises(TypeError, match="mas_kg"):
        hi.Controller("c1", mas_kg=1.0)
    with pytest.raises(ValueError, match="mass_kg = -1"):
        hi.Controller("c1", mass_kg=-1.0)
    with pytest.raises(ValueError, match="c2"):
        hi.Controller("c2", compensator="none")
    with pytest.raises(ValueError, match="reference"):
        hi.Controller("c1", reference="previous")
    # The reading is parsed as the CLI parses it (case ignored).
    hi.Controller("c1", reference="Rendered")
    with pytest.raises(ValueError, match="force_limit_n"):
        hi.Controller("c1", force_limit_n=0.0)
    with pytest.raises(ValueError, match="env_force_n"):
        hi.Controller("c1").replay(np.zeros(3), np.zeros(4))
