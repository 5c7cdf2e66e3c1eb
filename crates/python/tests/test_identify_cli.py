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


def test_log_arrays_of_the_wrong_shape_give_the_shape():
    t = np.arange(4) * 0.002
    with pytest.raises(TypeError, match=r"time_s': got an array of shape \(4, 2\), expected a 1-d"):
        hi.identify(np.zeros((4, 2)), t, t)
    with pytest.raises(TypeError, match=r"env_force_n': got an array of shape \(\), expected a 1-d"):
        hi.replay("c1", t, t, 1.0)
    with pytest.raises(TypeError, match=r"position_m': expected a 1-d array .*could not convert string"):
        hi.identify(t, t, ["x"] * 4)


def test_replay_rejects_bad_input():
    with pytest.raises(ValueError, match="same length"):
        hi.replay("c1", [0.0, 0.002], [0.001], [1.0, 1.0])
    with pytest.raises(ValueError, match="time_s"):
        hi.replay("c1", [0.0, 0.0], [0.001, 0.001], [1.0, 1.0])


def test_device_files_are_shared_with_the_cli(cli, tmp_path):
    log = str(tmp_path / "log.csv")
    hi.chirp(simulate_device=True, duration_s=3.0, seed=4, out=log)
    t, f, p = np.loadtxt(log, delimiter=",", skiprows=1).T
    # identify(save_device=...) writes the CLI's file, byte for byte.
    cli_dev, py_dev = str(tmp_path / "cli.toml"), str(tmp_path / "py.toml")
    subprocess.run([cli, "identify", "--in", log, "--save-device", cli_dev], check=True, capture_output=True)
    rec = hi.identify(t, f, p, log="log.csv", save_device=py_dev)
    assert open(py_dev).read() == open(cli_dev).read()
    device, provenance = hi.load_device(py_dev, identification=True)
    assert device == {k: rec[k] for k in ("mass_kg", "damping_ns_per_m", "coulomb_n")}
    assert provenance["log"] == "log.csv" and provenance["method"] == "equation-error"
    assert provenance["samples"] == rec["sampling"]["samples"]
    # The loaded device drives the analyses as --device-file drives the CLI's.
    want = cli_json(cli, "limits", "--device-file", cli_dev, "--json")
    assert hi.limits(**hi.load_device(cli_dev)) == want

    # save_device round-trips to the bit and is read by the CLI.
    own = str(tmp_path / "own.toml")
    hi.save_device(own, mass_kg=0.1 + 0.2, damping_ns_per_m=1 / 3)
    assert hi.load_device(own) == {"mass_kg": 0.1 + 0.2, "damping_ns_per_m": 1 / 3, "coulomb_n": 0.0}
    assert hi.load_device(own, identification=True)[1] is None
    got = cli_json(cli, "limits", "--device-file", own, "--json")
    assert got == hi.limits(mass_kg=0.1 + 0.2, damping_ns_per_m=1 / 3, coulomb_n=0.0)


def test_device_presets_and_bad_device_files(tmp_path):
    assert hi.device_presets() == ["omega7"]
    # The paper's Omega.7 (section V).
    assert hi.device_preset() == {"mass_kg": 0.285, "damping_ns_per_m": 0.739, "coulomb_n": 0.243}
    assert hi.limits(**hi.device_preset("omega7")) == hi.limits()
    with pytest.raises(ValueError, match="name = 'phantom' is invalid, expected one of omega7"):
        hi.device_preset("phantom")
    bad = tmp_path / "bad.toml"
    bad.write_text('[device]\nmass_kg = "heavy"\ndamping_ns_per_m = 1\n')
    with pytest.raises(ValueError, match="line 2"):
        hi.load_device(str(bad))
    bad.write_text("[device]\nmass_kg = -1\ndamping_ns_per_m = 1\n")
    with pytest.raises(ValueError, match=r"\[device\] .*mass_kg.*-1"):
        hi.load_device(str(bad))
    with pytest.raises(OSError, match="cannot read"):
        hi.load_device(str(tmp_path / "missing.toml"))
    with pytest.raises(ValueError, match="mass_kg"):
        hi.save_device(str(tmp_path / "x.toml"), mass_kg=0.0, damping_ns_per_m=1.0)
    assert not (tmp_path / "x.toml").exists()
    # A directory in the file's place: refused, nothing written.
    (tmp_path / "d.toml").mkdir()
    with pytest.raises(OSError, match="is a directory"):
        hi.save_device(str(tmp_path / "d.toml"), mass_kg=0.2, damping_ns_per_m=1.0)
