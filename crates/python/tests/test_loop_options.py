"""Loop parameters of the controllers from Python: computation delay, C4's ladder
options, and the registry's refusal of options a controller does not read."""

import math

import pytest

import haptic_iss as hi


def alpha_closed_form(m, b, h):
    # Condition III of Table 1 at zero rate: k - 1/2 = (1 + m^2) / (2 (b - m - h k)).
    qa, qb, qc = -2.0 * h, 2.0 * (b - m) + h, -(b - m) - (1.0 + m * m)
    d = math.sqrt(qb * qb - 4.0 * qa * qc)
    return max((-qb - d) / (2.0 * qa), (-qb + d) / (2.0 * qa))


def settled_stiffness(c, k_dis, x=0.002, steps=20000):
    f = 0.0
    for _ in range(steps):
        f = c.step(x, k_dis * x)
    return f / x


def test_c1_alpha_follows_the_delay_of_its_loop():
    m, b, t = 0.285, 0.739, 0.002
    for d in (0, 1, 2):
        c = hi.Controller("c1", delay_samples=d)
        k = settled_stiffness(c, 2000.0, steps=3000)
        assert k == pytest.approx(alpha_closed_form(m, b, t / 2 + d * t), rel=1e-6)


def test_c4_foh_caps_lower_with_a_coarse_encoder():
    # The device model taken as exact (model_tolerance 0), so the nominal loop sets the cap.
    free = settled_stiffness(hi.Controller("c4-foh", model_tolerance=0.0), 40000.0)
    noisy = settled_stiffness(hi.Controller("c4-foh", model_tolerance=0.0, encoder_resolution_m=1e-5), 40000.0)
    # Without the encoder: 5 % below the compensated loop's exact Z-width.
    zwidth = hi.sampled_certificate(compensator="foh", stiffness_n_per_m=[100.0])["zwidth_n_per_m"]
    assert free == pytest.approx(0.95 * zwidth, rel=1e-3)
    assert noisy < 0.7 * free


def test_options_a_controller_does_not_read_are_refused():
    assert "delay_samples" in hi.controller_options("c4")
    assert "compensator" not in hi.controller_options("c1")
    with pytest.raises(ValueError, match="not an option of c1"):
        hi.Controller("c1", compensator="foh")
    with pytest.raises(ValueError, match="not an option of vc"):
        hi.Controller("vc", delay_samples=1)
    with pytest.raises(ValueError, match="c4-foh"):
        hi.Controller("c4-foh", compensator="none")
    with pytest.raises(ValueError, match="delay_samples"):
        hi.Controller("c1", delay_samples=5)
    with pytest.raises(ValueError, match="unknown"):
        hi.controller_options("c9")
