"""The command line as a user meets it: Table I from `margins`, exit codes, one-line errors."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "humanoid_rmpc.app.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd or ROOT,
        timeout=120,
    )


def test_margins_reproduces_table_I():
    out = cli("margins", str(SCENARIOS / "paper_s1_shift.toml"))
    assert out.returncode == 0, out.stderr
    k = float(re.search(r"^k \(22\)\s+([\d.]+)", out.stdout, re.M).group(1))
    lo, hi = map(
        float, re.search(r"^KZ on y \(25\)\s+\[([-+\d.]+), ([-+\d.]+)\]", out.stdout, re.M).groups()
    )
    f_max = float(re.search(r"^f_max \(27\)\s+([\d.]+)", out.stdout, re.M).group(1))
    assert round(k, 1) == 57.6  # Table I
    assert round(lo, 3) == -0.051 and round(hi, 3) == 0.051  # Table I
    assert 48.0 <= f_max < 49.0  # Section IV: f_max = 48 N


def test_run_writes_summary_and_plot(tmp_path):
    summary, plot = tmp_path / "s.json", tmp_path / "f.png"
    out = cli(
        "run",
        str(SCENARIOS / "paper_s2_uncertainty.toml"),
        "--scheme",
        "ol",
        "--quiet",
        "--summary",
        str(summary),
        "--plot",
        str(plot),
    )
    assert out.returncode == 0, out.stderr
    data = json.loads(summary.read_text())
    assert data["scheme"] == "ol" and data["plant"] == "lipm" and data["completed"]
    assert data["cop_min_margin_m"] >= -1e-6 and data["tube_max_gauge"] <= 1 + 1e-9
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_failure_exit_code_is_1(tmp_path):
    summary = tmp_path / "s.json"
    out = cli(
        "run",
        str(SCENARIOS / "paper_s2_uncertainty.toml"),
        "--scheme",
        "cl",
        "--quiet",
        "--summary",
        str(summary),
    )
    assert out.returncode == 1
    assert json.loads(summary.read_text())["fell"] is True


BAD = [
    ("malformed", "duration_s = [", "paper_s1_shift.toml"),
    ("unknown key", {"mpc": {"schem": "ol"}}, "mpc.schem"),
    ("wrong type", {"timing": {"horizon": "16"}}, "timing.horizon"),
    ("negative period", {"timing": {"mpc_period_s": -0.1}}, "timing.mpc_period_s"),
    ("tau not dividing T", {"timing": {"tau_s": 0.003}}, "timing.mpc_period_s"),
    ("negative duration", {"duration_s": -1.0}, "duration_s"),
    ("W too large", {"uncertainty": {"w_y_m": [-0.08, 0.08]}}, "uncertainty.w_y_m"),
    ("unknown scheme", {"mpc": {"scheme": "mpc"}}, "mpc.scheme"),
]


def _write_variant(tmp_path: Path, change) -> Path:
    text = (SCENARIOS / "paper_s1_shift.toml").read_text()
    path = tmp_path / "paper_s1_shift.toml"
    if isinstance(change, str):
        path.write_text(change + "\n" + text)
        return path
    import tomllib

    data = tomllib.loads(text)
    for section, values in change.items():
        if isinstance(values, dict):
            data[section].update(values)
        else:
            data[section] = values
    path.write_text(_to_toml(data))
    return path


def _to_toml(data: dict) -> str:
    """A minimal TOML writer for the scenario dicts of these tests."""

    def value(v):
        return json.dumps(v) if not isinstance(v, bool) else str(v).lower()

    lines, tables = [], []
    for key, v in data.items():
        if isinstance(v, dict):
            tables.append((key, v))
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            tables.extend((f"[{key}]", item) for item in v)
        else:
            lines.append(f"{key} = {value(v)}")
    for name, table in tables:
        nested = [
            (k, v) for k, v in table.items() if isinstance(v, list) and v and isinstance(v[0], dict)
        ]
        lines.append(f"[{name}]")
        lines += [f"{k} = {value(v)}" for k, v in table.items() if (k, v) not in nested]
        for k, items in nested:
            for item in items:
                lines.append(f"[[{name}.{k}]]")
                lines += [f"{ik} = {value(iv)}" for ik, iv in item.items()]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(("label", "change", "field"), BAD, ids=[b[0] for b in BAD])
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, label, change, field):
    path = _write_variant(tmp_path, change)
    summary = tmp_path / "out" / "s.json"
    out = cli("run", str(path), "--quiet", "--summary", str(summary))
    assert out.returncode == 2, (label, out.stdout, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    assert field in lines[0], lines[0]
    assert not summary.exists() and not summary.parent.exists()


def test_bad_options_are_one_line_exit_2(tmp_path):
    for args, needle in [
        (("run", str(SCENARIOS / "paper_s1_shift.toml"), "--scheme", "xl"), "--scheme"),
        (("run", str(SCENARIOS / "paper_s1_shift.toml"), "--plant", "robot"), "--plant"),
        (("run", str(tmp_path / "missing.toml")), "missing.toml"),
        (
            ("run", str(SCENARIOS / "paper_s1_shift.toml"), "--summary", str(tmp_path / "s.txt")),
            "--summary",
        ),
        (("walk",), "invalid choice"),
    ]:
        out = cli(*args)
        assert out.returncode == 2, args
        lines = out.stderr.strip().splitlines()
        assert len(lines) == 1 and needle in lines[0], out.stderr


# ---- scenario selection: names, --set, --seed, --duration; list, --version ---------------------


def _in_process(args: list[str], capsys) -> tuple[int, str, str]:
    from humanoid_rmpc.app.cli import main

    code = main(args)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_version_and_list(capsys):
    from humanoid_rmpc import __version__

    code, out, _ = _in_process(["--version"], capsys)
    assert code == 0 and out.strip() == f"humanoid-rmpc {__version__}"
    code, out, _ = _in_process(["list"], capsys)
    import tomllib

    rows = dict(line.split(None, 1) for line in out.strip().splitlines())
    assert code == 0 and set(rows) == {p.stem for p in SCENARIOS.glob("*.toml")}
    for name, description in rows.items():
        data = tomllib.loads((SCENARIOS / f"{name}.toml").read_text(encoding="utf-8"))
        assert description.strip() == data["description"]


def test_a_shipped_name_runs_the_same_as_its_path(tmp_path, capsys):
    by_name, by_path = tmp_path / "name.json", tmp_path / "path.json"
    for scenario, path in (
        ("paper_s1_shift", by_name),
        (str(SCENARIOS / "paper_s1_shift.toml"), by_path),
    ):
        code, _, _ = _in_process(["run", scenario, "--quiet", "--summary", str(path)], capsys)
        assert code == 0
    a, b = json.loads(by_name.read_text()), json.loads(by_path.read_text())
    for timing in ("wall_s", "realtime_factor", "mpc_solve_us"):
        a.pop(timing), b.pop(timing)
    assert a == b


def test_set_seed_and_duration_reach_the_run(tmp_path, capsys):
    """--set (repeatable) and --duration change the run; --seed S gives random phase i the seed
    S + i (paper_s2's random phases are [[disturbance]] 1 and 2) and the plant the seed S."""
    from humanoid_rmpc import api

    summary = tmp_path / "s.json"
    args = ["run", "paper_s2_uncertainty", "--set", "mpc.scheme=ol", "--set"]
    args += ["disturbance[0].v_m=[0.0, -0.04]", "--duration", "4.0", "--seed", "11"]
    code, _, _ = _in_process([*args, "--quiet", "--summary", str(summary)], capsys)
    data = json.loads(summary.read_text())
    assert code == 0 and data["scheme"] == "ol" and data["duration_s"] == 4.0
    scenario = api.load(
        "paper_s2_uncertainty",
        ["mpc.scheme=ol", "disturbance[0].v_m=[0.0, -0.04]"],
        duration=4.0,
        seed=11,
    )
    assert [d.seed for d in scenario.disturbances] == [0, 12, 13]
    assert scenario.plant.seed == 11 and scenario.disturbances[0].v == (0.0, -0.04)
    run = api.simulate(scenario)
    assert run.summary["pushes"] == data["pushes"]  # the same draws as the CLI's run
    other = api.simulate(api.load("paper_s2_uncertainty", duration=4.0, seed=12))
    pushes = run.log["push"][run.log["time"] >= 3.0]
    assert not np.allclose(pushes, other.log["push"][other.log["time"] >= 3.0])


def test_margins_takes_a_name(capsys):
    code, out, _ = _in_process(["margins", "paper_s1_shift"], capsys)
    assert code == 0 and "57.6" in out


def test_model_error_over_seeds_is_the_hull_of_the_runs(tmp_path):
    """``model-error --seeds A-B`` runs each seed as ``run --seed S`` does and prints the hull
    of all of them. On the LIPM with a simulated CoP error drawn in 𝒩 (plant.seed = S) each
    seed's measured gap differs, stays inside the declared 𝒩, and the hull is their union."""
    import tomllib

    import tomli_w

    data = tomllib.loads((SCENARIOS / "paper_s3_walk.toml").read_text(encoding="utf-8"))
    data["duration_s"] = 3.0
    data["uncertainty"]["model_error_x_m"] = [-0.002, 0.002]
    data["uncertainty"]["model_error_y_m"] = [-0.003, 0.003]
    data["plant"]["model_error"] = True
    path = tmp_path / "noisy.toml"
    path.write_text(tomli_w.dumps(data), encoding="utf-8")
    out = cli("model-error", str(path), "--plant", "lipm", "--seeds", "3-5")
    assert out.returncode == 0, out.stderr
    number = r"([-+][\d.]+)"
    rows = re.findall(
        rf"^paper_s3_walk\s+rcl\s+(\d+) completed\s+\[{number}, {number}\] \[{number}, {number}\]",
        out.stdout,
        re.M,
    )
    assert [int(r[0]) for r in rows] == [3, 4, 5]
    gaps = np.array([[float(v) for v in r[1:]] for r in rows]) * 1e-3  # [m] x lo, hi, y lo, hi
    assert len({tuple(g) for g in gaps}) == 3  # the seeds draw different errors
    assert np.all(gaps[:, [0, 2]] >= [-0.002, -0.003]) and np.all(gaps[:, [1, 3]] <= [0.002, 0.003])
    hull = re.search(r"model_error_x_m = \[(.*?)\], model_error_y_m = \[(.*?)\]", out.stdout)
    x, y = (np.array([float(v) for v in g.split(",")]) for g in hull.groups())
    assert x[0] <= gaps[:, 0].min() + 1e-5 and x[1] >= gaps[:, 1].max() - 1e-5
    assert y[0] <= gaps[:, 2].min() + 1e-5 and y[1] >= gaps[:, 3].max() - 1e-5
    bad = cli("model-error", str(path), "--plant", "lipm", "--seeds", "5-3")
    assert bad.returncode == 2 and "--seeds" in bad.stderr and len(bad.stderr.splitlines()) == 1
