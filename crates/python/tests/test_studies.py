"""simulate, sweep and faults: the same records as the CLI's --json for the same inputs."""

import json
import subprocess

import numpy as np
import pytest

import haptic_iss as hi


def cli_json(cli, tmp_path, *args):
    out = subprocess.run(
        [cli, *args, "--json", "--out", str(tmp_path / "out")], check=True, capture_output=True, text=True
    ).stdout
    return json.loads(out)


def test_simulate_matches_the_cli_and_returns_the_trace(cli, tmp_path):
    r = hi.simulate("c4", "zwidth")
    trace = r.pop("trace")
    assert r == cli_json(cli, tmp_path, "simulate", "--controller", "c4", "--scenario", "zwidth")
    assert r["schema_version"] == 1
    # 4 s at T = 2 ms; the metrics' sample count is the trace's length.
    n = r["metrics"]["samples"]
    assert n == 2000 and isinstance(trace["t_s"], np.ndarray) and len(trace["t_s"]) == n
    assert r["certificate_violations"] == 0


def test_sweep_matches_the_cli(cli, tmp_path):
    r = hi.sweep(["passthrough", "c4"], stiffness_n_per_m=[300.0, 1000.0])
    assert r == cli_json(cli, tmp_path, "sweep", "--controller", "passthrough,c4", "--stiffness-n-per-m", "300,1000")
    # Pass-through is stable below 2 b_d / T = 739 N/m only.
    verdicts = {(c["controller"], c["stiffness_n_per_m"]): c["verdict"] for c in r["cells"]}
    assert verdicts[("passthrough", 300.0)] == "stable" and verdicts[("passthrough", 1000.0)] != "stable"
    grid = hi.sweep(["c4"], k_min_n_per_m=200.0, k_max_n_per_m=800.0, points=3)["stiffness_grid_n_per_m"]
    assert grid == pytest.approx([200.0, 400.0, 800.0], rel=1e-12)


def test_faults_matches_the_cli(cli, tmp_path):
    r = hi.faults(["c4", "c1"], stiffness=[5000.0], duration_s=5.0)
    assert r == cli_json(
        cli, tmp_path, "faults", "--controller", "c4,c1", "--stiffness-n-per-m", "5000", "--duration-s", "5"
    )
    for row in r["rows"]:
        if row["controller"] == "c4" and row["within_c4_model_margin"]:
            assert row["certificate_violations"] == 0, row
    assert "m_d +30%" in r["faults_outside_c4_model_margin"]


def without_wall_times(value):
    """The record with every `wall_time_s` (the report's and each run's) left out."""
    if isinstance(value, dict):
        return {k: without_wall_times(v) for k, v in value.items() if k != "wall_time_s"}
    if isinstance(value, list):
        return [without_wall_times(v) for v in value]
    return value


def test_reproduce_matches_the_cli_report(cli, tmp_path):
    r = hi.reproduce()
    out = tmp_path / "reproduce"
    subprocess.run([cli, "reproduce", "--out", str(out)], check=True, capture_output=True)
    written = json.loads((out / "report.json").read_text())
    assert without_wall_times(r) == without_wall_times(written)
    checks = r["reference_checks"]
    assert len(checks) == 17 and all(c["holds"] for c in checks), [c for c in checks if not c["holds"]]
    with pytest.raises(ValueError, match="scenario"):
        hi.reproduce(scenario="no-such-scenario")


def test_defaults_run_without_arguments():
    s = hi.sweep()
    assert len(s["cells"]) == 10 * 40
    f = hi.faults()
    assert len(f["rows"]) == 10 * 11 * 3


def test_bad_values_name_the_keyword():
    with pytest.raises(ValueError, match="controllers = 'c9'"):
        hi.sweep(["c9"])
    with pytest.raises(ValueError, match="jitter_fraction = 1.5"):
        hi.faults(jitter_fraction=1.5)
    with pytest.raises(ValueError, match="k_max_n_per_m = 50"):
        hi.sweep(k_max_n_per_m=50.0)


def test_monitor_every_iss_watches_c1_too():
    # C1 has no sampled-loop certificate of its own: watched only when asked, as the CLI's --monitor-every-iss.
    plain = hi.sweep(["c1"], stiffness_n_per_m=[100.0])
    watched = hi.sweep(["c1"], stiffness_n_per_m=[100.0], monitor_every_iss=True)
    assert plain["cells"][0]["certificate_violations"] is None
    assert isinstance(watched["cells"][0]["certificate_violations"], int)
    rows = hi.faults(["c1"], stiffness=[5000.0], duration_s=1.0, monitor_every_iss=True)["rows"]
    assert all(isinstance(r["certificate_violations"], int) for r in rows)


def test_a_stiffness_list_and_grid_arguments_are_not_both_taken():
    with pytest.raises(ValueError, match="stiffness_n_per_m is given with"):
        hi.sweep(["c1"], stiffness_n_per_m=[100.0], points=5)
    grid = hi.sweep(["c1"], points=2, k_min_n_per_m=100.0, k_max_n_per_m=200.0)["stiffness_grid_n_per_m"]
    assert grid == pytest.approx([100.0, 200.0], rel=1e-12)
