"""identify, chirp and replay return the same records as the CLI's --json for the same inputs."""

import json
import subprocess

import numpy as np
import pytest

import haptic_iss as hi


def cli_json(cli, *args):
    out = subprocess.run([cli, *args], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def test_chirp_and_identify_equal_the_cli(cli, tmp_path):
    log = str(tmp_path / "log.csv")
    args = ["--simulate-device", "--duration-s", "3", "--seed", "4"]
    rec_cli = cli_json(cli, "chirp", *args, "--out", log, "--json")
    py_log = str(tmp_path / "py.csv")
    rec_py = hi.chirp(simulate_device=True, duration_s=3.0, seed=4, out=py_log)
    assert rec_py["schema_version"] == 1
    assert {**rec_py, "out": log} == rec_cli
    # The same bytes: both call the library's writer.
    assert open(py_log).read() == open(log).read()

    t, f, p = np.loadtxt(log, delimiter=",", skiprows=1).T
    for method in ["equation-error", "output-error"]:
        want = cli_json(cli, "identify", "--in", log, "--method", method, "--json")
        got = hi.identify(t, f, p, method=method, log=log)
        assert got == want, method
    # Identification recovers the Omega.7 the log was simulated from (paper section V).
    assert got["mass_kg"] == pytest.approx(0.285, rel=0.03)


def test_replay_equals_the_cli(cli, tmp_path):
    n = 200
    t = np.arange(n) * 0.002
    x = np.clip(np.sin(np.linspace(0, np.pi, n)) * 0.01, 0, None)
    f_e = 5000 * x**1.5
    traj = tmp_path / "t.csv"
    with open(traj, "w") as fh:
        fh.write("time_s,position_m,env_force_n\n")
        for row in zip(t, x, f_e):
            fh.write(",".join(repr(float(v)) for v in row) + "\n")
    for kind in ["c1", "passthrough"]:
        want = cli_json(cli, "replay", "--controller", kind, "--in", str(traj), "--out", str(tmp_path / "o.csv"), "--json")
        got = hi.replay(kind, t, x, f_e)
        assert got == want, kind
    assert got["rendered_force_n"] == pytest.approx(list(f_e))  # pass-through renders F_e
    assert set(["displayed_stiffness_n_per_m", "rendered_stiffness_n_per_m"]) <= set(got)


def test_replay_rejects_bad_input():
    with pytest.raises(ValueError, match="same length"):
        hi.replay("c1", [0.0, 0.002], [0.001], [1.0, 1.0])
    with pytest.raises(ValueError, match="time_s"):
        hi.replay("c1", [0.0, 0.0], [0.001, 0.001], [1.0, 1.0])
