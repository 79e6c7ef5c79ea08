"""Campaigns: the same rows on the process pool and on a Dask LocalCluster, nothing lost to a
killed worker or a raising run, resumption, the paper's f_max, one-line errors for bad files."""

from __future__ import annotations

import json
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from humanoid_rmpc.app.cli import main
from humanoid_rmpc.campaign.driver import run_campaign
from humanoid_rmpc.campaign.execute import FAULT_ENV
from humanoid_rmpc.campaign.grid import expand
from humanoid_rmpc.campaign.spec import load_campaign

ROOT = Path(__file__).resolve().parents[1]
BASE = ROOT / "scenarios" / "paper_s2_uncertainty.toml"
W_PUSH = 0.05 * 58.0 * 9.81 / 0.8  # [N] Table I's W = ±0.05 m as a push, m ω² v (27): 35.6 N

# A tiny LIPM campaign: one foot at the margin boundary, a constant push towards it from 0.5 s
# to the end (3 s), inside Table I's W (20 N) and beyond it (45 N), OL and CL and RCL: 2 × 3 runs,
# plus a random seed axis on a random_T phase to exercise random draws (2 samples): 12 runs.
TINY = f"""
name = "tiny"
scenario = "{BASE.as_posix()}"
samples = 2
seed = 5

[set]
duration_s = 3.5
disturbance = [{{ kind = "random_T", start_s = 0.2, end_s = 0.5, seed = 0 }}]

[axes]
"mpc.scheme" = ["ol", "cl", "rcl"]
"disturbance[0].seed" = {{ integers = [0, 1000] }}

[push]
magnitude_n = [20.0, 45.0]
direction_deg = [90.0]
onset_s = [0.5]
duration_s = [3.0]

[record]
summary = ["cp_final_m", "pushes.count"]
"""


def _write(tmp_path: Path, text: str, name: str = "tiny.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _rows(out: Path) -> list[dict]:
    return pq.read_table(out / "results.parquet").to_pylist()


def _comparable(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in ("wall_s",)} for r in rows]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny campaign run once on a 2-process pool: (campaign file, rows)."""
    tmp = tmp_path_factory.mktemp("tiny")
    path = _write(tmp, TINY)
    run_campaign(path, tmp / "pool", workers=2, progress=False)
    return path, _rows(tmp / "pool")


def test_tiny_campaign_rows_hold_the_theory(tiny):
    _, rows = tiny
    assert len(rows) == 12 and len({r["run_id"] for r in rows}) == 12
    for r in rows:
        assert r["status"] == "ran" and r["attempts"] == 1
        assert r["push_max_n"] >= r["push_magnitude_n"] - 1e-9  # the push was applied
        # recorded summary fields: the random_T phase draws 3 pushes, then the constant one
        assert r["summary.pushes.count"] >= 2 and len(json.loads(r["summary.cp_final_m"])) == 2
    for r in rows:
        inside_w = r["push_magnitude_n"] < W_PUSH
        if r["scheme"] in ("ol", "rcl") and inside_w:
            # pushes in W: the CoP stays in 𝒫 and the tracking error in Z (16), (19)
            assert r["survived"] and r["cop_min_margin_m"] >= -1e-6
            assert r["tube_max_gauge"] <= 1.0 + 1e-6
        if not inside_w:  # 45 N > W: the error leaves Z
            assert r["tube_max_gauge"] > 1.0
        if r["scheme"] == "cl":  # a persistent push towards the boundary: CL loses (29)
            assert not r["survived"] and r["mpc_relaxed"] > 0
    # the random draws are shared by the schemes: the same two seeds for each
    seeds = {
        s: sorted({r["disturbance_seeds"] for r in rows if r["scheme"] == s})
        for s in "ol cl rcl".split()
    }
    assert seeds["ol"] == seeds["cl"] == seeds["rcl"] and len(seeds["ol"]) == 2


def test_run_ids_are_stable_and_the_push_is_what_the_axes_say(tiny):
    path, rows = tiny
    runs = expand(load_campaign(path)).runs
    assert [r.run_id for r in runs] == [r["run_id"] for r in rows]
    for run in runs:
        data = run.scenario_data()
        push = data["disturbance"][-1]
        assert push["kind"] == "constant" and push["start_s"] == 0.5 and push["end_s"] == 3.5
        assert push["force_n"][0] == pytest.approx(0.0, abs=1e-12)
        assert push["force_n"][1] == pytest.approx(run.values["push_magnitude_n"])
        assert run.values["push_impulse_ns"] == pytest.approx(3.0 * push["force_n"][1])


@contextmanager
def _local_cluster(config: dict | None = None):
    """A client of a real 2-worker Dask LocalCluster on 127.0.0.1 (single-threaded processes),
    under the Dask ``config`` given."""
    distributed = pytest.importorskip("distributed")
    import dask

    with (
        dask.config.set(config or {}),
        distributed.LocalCluster(
            host="127.0.0.1",
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        yield client


def test_local_cluster_gives_the_same_rows(tiny, tmp_path):
    path, rows = tiny
    with _local_cluster() as client:
        run_campaign(path, tmp_path / "dask", client=client, progress=False)
    assert _comparable(_rows(tmp_path / "dask")) == _comparable(rows)


def _faulty(path: Path) -> tuple[str, str]:
    runs = expand(load_campaign(path)).runs
    return runs[9].run_id, runs[4].run_id  # one to kill its worker, one to raise


def _check_faults(rows: list[dict], reference: list[dict], killer: str, raiser: str, died: str):
    by_id = {r["run_id"]: r for r in rows}
    assert len(rows) == len(reference)
    for ref in _comparable(reference):
        row = {k: v for k, v in by_id[ref["run_id"]].items() if k != "wall_s"}
        if ref["run_id"] in (killer, raiser):
            assert row["status"] == "error" and row["attempts"] == 2 and not row["survived"]
        else:  # nothing else lost or changed
            assert row == ref
    assert "fault injected" in by_id[raiser]["message"]
    assert died in by_id[killer]["message"]


def test_pool_loses_only_the_run_that_kills_its_worker_or_raises(tiny, tmp_path, monkeypatch):
    path, rows = tiny
    killer, raiser = _faulty(path)
    monkeypatch.setenv(FAULT_ENV, f"exit:{killer},raise:{raiser}")
    summary = run_campaign(path, tmp_path / "pool", workers=2, progress=False)
    assert summary["total"]["errors"] == 2 and summary["complete"]
    _check_faults(_rows(tmp_path / "pool"), rows, killer, raiser, "worker process")


def test_local_cluster_loses_only_the_run_that_kills_its_worker(tiny, tmp_path, monkeypatch):
    path, rows = tiny
    killer, raiser = _faulty(path)
    monkeypatch.setenv(FAULT_ENV, f"exit:{killer},raise:{raiser}")
    # The scheduler declares a task bad after the first worker it kills (default: 3), and hands
    # each single-threaded worker one task at a time, so no innocent task dies with the killer.
    config = {
        "distributed.scheduler.allowed-failures": 0,
        "distributed.scheduler.worker-saturation": 1.0,
    }
    with _local_cluster(config) as client:
        run_campaign(path, tmp_path / "dask", client=client, progress=False)
    _check_faults(_rows(tmp_path / "dask"), rows, killer, raiser, "KilledWorker")


def test_resume_runs_only_what_is_missing(tiny, tmp_path):
    path, rows = tiny
    out = tmp_path / "resume"
    run_campaign(path, out, workers=1, progress=False)
    files = sorted((out / "runs").glob("*.json"))
    removed = [files[0], files[5]]
    kept = {p: p.stat().st_mtime_ns for p in files if p not in removed}
    for p in removed:
        p.unlink()
    summary = run_campaign(path, out, workers=1, progress=False)
    assert summary["this_invocation"]["runs"] == 2
    assert summary["this_invocation"]["skipped"] == len(rows) - 2
    assert all(p.stat().st_mtime_ns == t for p, t in kept.items())  # finished runs untouched
    assert _comparable(_rows(out)) == _comparable(rows)
    again = run_campaign(path, out, workers=1, progress=False)
    assert again["this_invocation"]["runs"] == 0


def test_lipm_fmax_finds_the_theoretical_f_max(tmp_path):
    """The shipped campaign: with W designed for F, OL and RCL survive every push up to
    f_max = 48.9 N and no controller exists beyond; CL fails for the smallest push; with W fixed
    at Table I, OL and RCL survive exactly the pushes in W."""
    summary = run_campaign(
        ROOT / "campaigns" / "lipm_fmax.toml", tmp_path / "fmax", workers=2, progress=False
    )
    f_max = summary["f_max_n"]
    assert 48.0 < f_max < 49.0  # Section IV: 48 N
    groups = {(g["scheme"], g["push_design_w"]): g for g in summary["groups"]}
    for scheme in ("ol", "rcl"):
        designed = groups[(scheme, "per_push")]
        assert designed["empirical_f_max_n"] == pytest.approx(f_max)  # 1.0 f_max survived
        assert designed["first_failure_n"] > f_max and designed["rejected"] > 0
        assert designed["cop_violations"] == 0 and designed["falls"] == 0
        fixed = groups[(scheme, "fixed")]
        assert 0.7 * f_max < fixed["empirical_f_max_n"] <= W_PUSH < fixed["first_failure_n"]
    for design in ("per_push", "fixed"):
        cl = groups[("cl", design)]
        assert cl["empirical_f_max_n"] == 0.0 and cl["first_failure_n"] <= 0.01 * f_max
    rows = _rows(tmp_path / "fmax")
    assert all(
        r["status"] == "rejected"
        for r in rows
        if r["push_magnitude_f_max"] > 1.0 + 1e-9 and r["push_design_w"] == "per_push"
    )
    assert (tmp_path / "fmax" / "survival.png").read_bytes()[:4] == b"\x89PNG"


BAD = [
    ("unknown key", "samplez = 3\n", "samplez: unknown key"),
    ("missing scenario", 'scenario = "nope.toml"\n', "scenario: an existing file"),
    (
        "bad axis value",
        '[axes]\n"mpc.scheme" = ["ol", "xx"]\n',
        'axes."mpc.scheme" (mpc.scheme): expected one of ol, cl, rcl',
    ),
    (
        "bad set value",
        '[set]\n"timing.horizon" = 0\n',
        'set."timing.horizon" (timing.horizon): must be an integer in [1, 100]',
    ),
    (
        "unknown field",
        '[axes]\n"mpc.schme" = ["ol"]\n',
        'axes."mpc.schme" (mpc.schme): unknown key',
    ),
    (
        "negative magnitude",
        "[push]\nmagnitude_n = [1.0, -2.0]\ndirection_deg = [0.0]\n"
        "onset_s = [1.0]\nduration_s = [1.0]\n",
        "push.magnitude_n[1]: must be in [0, 1e+08] N",
    ),
    (
        "two magnitudes",
        "[push]\nmagnitude_n = [1.0]\nmagnitude_f_max = [1.0]\n",
        "push.magnitude_n: give exactly one of",
    ),
    (
        "bad distribution",
        '[axes]\n"plant.seed" = { normal = [0, 1] }\n',
        'axes."plant.seed": a list',
    ),
    ("samples without random", "samples = 4\n", "samples: 1 when no axis is random"),
    (
        "push too long",
        "[push]\nmagnitude_n = [1.0]\ndirection_deg = [0.0]\nonset_s = [1.0]\nduration_s = [0.0]\n",
        "push.duration_s[0]: must be in (0, 600] s",
    ),
]


@pytest.mark.parametrize(("case", "text", "message"), BAD, ids=[b[0] for b in BAD])
def test_bad_campaign_files_are_one_line_errors(tmp_path, capsys, case, text, message):
    head = "" if text.startswith("scenario") else f'scenario = "{BASE.as_posix()}"\n'
    path = _write(tmp_path, head + text, "bad.toml")
    out = tmp_path / "out"
    assert main(["campaign", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not out.exists()  # nothing written


def test_cli_campaign_exit_codes(tmp_path):
    """A real process: exit 2 and one line for a bad file, nothing written; 0 for a campaign
    whose runs all finished (here one CL run that falls: the outcome is in the table)."""
    cmd = [sys.executable, "-m", "humanoid_rmpc.app.cli", "campaign"]
    head = f'scenario = "{BASE.as_posix()}"\n'
    bad = _write(tmp_path, head + '[axes]\n"mpc.scheme" = "ol"\n', "b.toml")
    out = subprocess.run(
        [*cmd, str(bad), "--out", str(tmp_path / "b")], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    assert 'axes."mpc.scheme"' in out.stderr and not (tmp_path / "b").exists()
    good = _write(tmp_path, head + '[set]\n"mpc.scheme" = "cl"\n', "g.toml")
    out = subprocess.run(
        [*cmd, str(good), "--out", str(tmp_path / "g"), "--workers", "1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    (row,) = _rows(tmp_path / "g")
    assert row["scheme"] == "cl" and row["fell"] and not row["survived"]  # paper scenario 2
    assert "1 runs" in out.stdout


def test_random_push_times_land_on_the_tick_grid(tmp_path):
    """Onsets and durations drawn from continuous distributions are rounded to the tick τ (a
    scenario's push times must lie on it), and the rows hold the times the push had."""
    text = TINY.replace("onset_s = [0.5]", "onset_s = { uniform = [0.3, 1.2] }").replace(
        "duration_s = [3.0]", "duration_s = { uniform = [0.001, 1.0] }"
    )
    runs = expand(load_campaign(_write(tmp_path, text))).runs
    tau = 0.005  # [s] the base scenario's tick
    assert len({r.values["push_onset_s"] for r in runs}) > 1
    for run in runs:
        push = run.scenario_data()["disturbance"][-1]
        for seconds in (push["start_s"], push["end_s"] - push["start_s"]):
            assert abs(seconds / tau - round(seconds / tau)) < 1e-9
        assert push["start_s"] == run.values["push_onset_s"]
        assert push["end_s"] - push["start_s"] >= tau - 1e-12
        assert 0.3 - tau / 2 <= push["start_s"] <= 1.2 + tau / 2


def test_a_workers_shared_setups_give_the_rows_of_fresh_ones(tiny, monkeypatch):
    """The runs of a worker share one setup per controller (campaign/setups.py): in any order,
    their rows are those of runs that each build their own."""
    import random

    from humanoid_rmpc.campaign import execute
    from humanoid_rmpc.campaign.setups import SetupCache

    path, _ = tiny
    runs = list(expand(load_campaign(path)).runs)
    random.Random(3).shuffle(runs)
    shared = SetupCache()
    monkeypatch.setattr(execute, "SETUPS", shared)
    reused = [execute.run_one(r) for r in runs]
    assert (shared.misses, shared.hits) == (3, len(runs) - 3)  # one controller per scheme
    fresh = SetupCache(capacity=0)
    monkeypatch.setattr(execute, "SETUPS", fresh)
    built = [execute.run_one(r) for r in runs]
    assert fresh.hits == 0
    assert _comparable(reused) == _comparable(built)


def test_a_different_w_is_a_different_setup():
    from dataclasses import replace

    from humanoid_rmpc.campaign.setups import SetupCache
    from humanoid_rmpc.scenario.schema import load_scenario

    base = load_scenario(BASE)
    smaller = replace(base, uncertainty=replace(base.uncertainty, w_y=(-0.02, 0.02)))
    cache = SetupCache()
    a, b = cache.setup(base), cache.setup(smaller)
    assert cache.misses == 2
    assert a.tightened[0].area() < b.tightened[0].area()  # (19) tightens more for a larger W
    assert cache.setup(replace(base, duration=1.0)).margins is a.margins
