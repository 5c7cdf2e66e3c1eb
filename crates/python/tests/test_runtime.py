"""haptic_iss.Loop: the real-time loop on the simulated device, with walls changed at
100 Hz from Python during the run. Timing figures are not asserted (they belong to
`cargo run --release -p haptic-iss-runtime --example jitter`)."""

import pathlib
import time

import numpy as np
import pytest

import haptic_iss as hi

PAPER = pathlib.Path(__file__).resolve().parents[3] / "scenarios" / "paper.toml"


def short_paper(tmp_path, duration_s, window_start_s):
    """The paper scenario cut to its first seconds (the hand reaches the wall after 1 s)."""
    text = PAPER.read_text()
    text = text.replace("duration_s = 19.0", f"duration_s = {duration_s}")
    text = text.replace("window_start_s = 4.0", f"window_start_s = {window_start_s}")
    text = text.replace("window_end_s = 15.0", f"window_end_s = {duration_s}")
    p = tmp_path / "short.toml"
    p.write_text(text)
    return p, text


def test_the_loop_on_the_sim_device_is_simulate(tmp_path):
    path, text = short_paper(tmp_path, 1.6, 1.0)
    # A loaded test machine must not trip the watchdog: a trip zeroes the force.
    with hi.Loop(device="sim", controller="c2", scenario=str(path), watchdog_periods=1e4) as lp:
        assert lp.running
        lp.wait()
    live = lp.stats()
    offline = hi.simulate("c2", scenario_toml=text, record=False)["metrics"]
    assert live["stop_reason"] == "duration"
    assert live["watchdog_trips"] == 0
    assert live["samples"] == 800
    assert offline["contact_samples"] > 200
    # The same run to the bit: every metric simulate() reports.
    for key, value in offline.items():
        assert live["metrics"][key] == value, key
    log = lp.log()
    assert len(log["t_s"]) == 800
    assert np.all(np.diff(log["sample"]) == 1)


def test_walls_set_at_100_hz_apply_at_sample_boundaries(tmp_path):
    path, _ = short_paper(tmp_path, 2.2, 1.0)
    stiffness = [1000.0 + 10.0 * i for i in range(150)]
    with hi.Loop(device="sim", controller="passthrough", scenario=str(path), rate_hz=1000.0,
                 watchdog_periods=1e4) as lp:
        for k in stiffness:
            lp.set_environment("linear", stiffness=k, damping=0.0)
            time.sleep(0.01)
        lp.set_controller("c1")
        lp.wait()
    st = lp.stats()
    assert st["stop_reason"] == "duration"
    assert 0 < st["wall_changes"] <= len(stiffness)
    assert st["controller_changes"] == 1
    log = lp.log()
    x, f = log["measured_position_m"], log["env_force_n"]
    inside = x > 0
    assert inside.sum() > 300, "the hand reached the wall"
    # Every sample in contact rendered one whole wall: F_e = k·x for one of the k set...
    k = f[inside] / x[inside]
    idx = np.rint((k - 1000.0) / 10.0).astype(int)
    assert np.all((idx >= 0) & (idx < len(stiffness)))
    assert np.allclose(k, np.array(stiffness)[idx], rtol=1e-12, atol=0.0)
    # ... and the walls came in the order they were set, never back.
    assert np.all(np.diff(idx) >= 0)
    print("deadline misses during the changes:", st["deadline_misses"], "of", st["samples"])


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="rate_hz"):
        hi.Loop(rate_hz=20000.0)
    with pytest.raises(ValueError, match="device"):
        hi.Loop(device="serial")
    with pytest.raises(ValueError, match="peer"):
        hi.Loop(device="udp")
    with pytest.raises(ValueError, match="peer is invalid with device = 'sim'"):
        hi.Loop(device="sim", peer="127.0.0.1:5555")
    with pytest.raises(ValueError, match="peer = 'no-such-host.invalid:1' is invalid"):
        hi.Loop(device="udp", peer="no-such-host.invalid:1")
    # A controller runs at its loop's rate: another period is refused, not replaced.
    with pytest.raises(ValueError, match=r"period_s = 0.0005 is invalid, expected the loop's period 0.002"):
        hi.Loop(controller="c2", period_s=0.0005)
    # The paper scenario's period is 2 ms: a spin must be shorter.
    with pytest.raises(ValueError, match="spin_us: got 2000, expected .* below the period 2000"):
        hi.Loop(spin_us=2000.0)
    lp = hi.Loop(duration_s=0.05)
    with pytest.raises(RuntimeError, match="not running"):
        lp.set_environment()
    with lp:
        with pytest.raises(ValueError, match="stiffness"):
            lp.set_environment("linear", stiffness=-1.0)
        with pytest.raises(ValueError, match="kind"):
            lp.set_environment("spring")
        with pytest.raises(ValueError, match="period_s = 0.001 is invalid"):
            lp.set_controller("c1", period_s=0.001)
    with pytest.raises(RuntimeError, match="started already"):
        lp.start()


def test_ctrl_c_in_wait_stops_the_loop_and_raises_keyboard_interrupt():
    # The paper scenario runs 19 s; SIGINT after 1 s must end wait() at once, with the
    # loop stopped (its record says so) rather than after the run.
    import signal
    import subprocess
    import sys

    script = (
        "import time, haptic_iss as hi\n"
        "t = time.monotonic()\n"
        "lp = hi.Loop(device='sim', controller='c2', scenario='paper', watchdog_periods=1000.0)\n"
        "try:\n"
        "    with lp:\n"
        "        print('started', flush=True)\n"
        "        lp.wait()\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', lp.stats()['stop_reason'], round(time.monotonic() - t, 1), flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    words = out.split()
    assert words[:2] == ["interrupted", "requested"], out
    assert float(words[2]) < 10.0, out


def test_other_threads_run_while_a_udp_loop_waits_for_its_bridge():
    """Opening a udp device waits for the bridge (up to timeout_s); it used to hold the
    GIL the whole time, freezing every other Python thread (a bridge in the same
    process could never answer)."""
    import threading

    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    t = threading.Thread(target=tick)
    t.start()
    try:
        lp = hi.Loop(device="udp", peer="127.0.0.1:9", timeout_s=0.5, duration_s=0.1)
        start = time.monotonic()
        with pytest.raises(Exception):
            lp.start()  # no bridge answers on the discard port
        end = time.monotonic()
    finally:
        done.set()
        t.join()
    during = [x for x in ticks if start < x < end]
    assert end - start >= 0.4, end - start
    assert len(during) >= 5, f"{len(during)} ticks in {end - start:.2f} s"
