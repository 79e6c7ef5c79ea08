"""A corpus of malformed inputs, as a headless batch user meets them: every declared field deleted,
of the wrong type, NaN/inf, out of its range; unknown keys; rules between fields; encodings,
nesting, sizes, paths, options. Each must give exit code 2 and exactly one line on stderr naming
the field, within 5 s, with nothing written and no traceback.

The field mutations are generated from the schema's declarations (so a new field is fuzzed as
soon as it is declared); the expected field name is the mutated field's dotted path. Cases run
in-process through the CLI's ``main`` (fast); a few run through a real subprocess (a named pipe,
encodings, deep nesting) where the process boundary matters.
"""

from __future__ import annotations

import copy
import math
import os
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest
import tomli_w

from humanoid_rmpc.app.cli import main
from humanoid_rmpc.scenario.schema import SECTIONS
from humanoid_rmpc.scenario.spec import Spec, specs

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
TIME_LIMIT = 5.0  # [s] per case
LIPM, WALK, STEPPING = "paper_s2_uncertainty", "walk_forward", "push_recovery_stepping"


def _data(name: str) -> dict:
    return tomllib.loads((SCENARIOS / f"{name}.toml").read_text(encoding="utf-8"))


# Where each table of the schema is mutated: (base scenario, dotted prefix, path into its dict).
TABLES = {
    "": (LIPM, "", ()),
    "robot": (LIPM, "robot", ("robot",)),
    "timing": (LIPM, "timing", ("timing",)),
    "mpc": (LIPM, "mpc", ("mpc",)),
    "uncertainty": (LIPM, "uncertainty", ("uncertainty",)),
    "plan": (LIPM, "plan", ("plan",)),
    "plan.walk": (WALK, "plan.walk", ("plan", "walk")),
    "plan.adapt": (STEPPING, "plan.adapt", ("plan", "adapt")),
    "plan.phases[]": (LIPM, "plan.phases[0]", ("plan", "phases", 0)),
    "plan.desired[]": (LIPM, "plan.desired[0]", ("plan", "desired", 0)),
    "disturbance[]": (LIPM, "disturbance[0]", ("disturbance", 0)),  # a constant phase
    "plant": (LIPM, "plant", ("plant",)),
}
# Fields that exist only in another base or element: (base, prefix, path).
SPECIAL = {
    ("uncertainty", "push_max_n"): (WALK, "uncertainty", ("uncertainty",)),
    ("disturbance[]", "scale"): (LIPM, "disturbance[1]", ("disturbance", 1)),  # random_T
    ("disturbance[]", "seed"): (LIPM, "disturbance[1]", ("disturbance", 1)),
}


def _outside(spec: Spec, i: int = 0) -> list[tuple[str, float]]:
    low, high = spec.bounds(i)
    cast = int if spec.kind == "integer" else float
    out = []
    if low is not None:
        out.append(("below its range", cast(low if spec.low_open else low - max(1, abs(low)))))
    if high is not None:
        out.append(("above its range", cast(high + max(1, abs(high)))))
    return out


def _mutations(spec: Spec) -> list[tuple[str, object]]:
    """(label, bad value) pairs for one declared field."""
    kind = spec.kind
    if kind == "number":
        bad = [("a string", "1.0"), ("a boolean", True), ("an array", [1.0])]
        bad += [("NaN", math.nan), ("inf", math.inf), ("-inf", -math.inf)]
        bad += [("1e308", 1e308), ("-1e308", -1e308), *_outside(spec)]
        return bad
    if kind == "integer":
        return [("a float", 1.5), ("a string", "16"), ("NaN", math.nan), *_outside(spec)]
    if kind == "boolean":
        return [("a string", "yes"), ("an integer", 1)]
    if kind in ("string", "choice"):
        bad = [("a number", 1), ("an array", ["a"])]
        return bad + ([("not a choice", "nonsense")] if kind == "choice" else [])
    size = spec.size
    ok = [0.0] * size
    bad = [("a string", "x"), ("too short", ok[:-1]), ("too long", ok + [0.0])]
    bad += [("element NaN", [math.nan, *ok[1:]]), ("element inf", [*ok[:-1], math.inf])]
    bad += [("element a string", ["0", *ok[1:]])]
    for i in range(size):
        bad += [
            (f"element {i} {label}", ok[:i] + [v] + ok[i + 1 :]) for label, v in _outside(spec, i)
        ]
    if kind == "interval":
        bad.append(("reversed", [0.01, -0.01]))
    return bad


def _generated() -> list[tuple[str, str, list, object, str]]:
    """(id, base, dict path, mutation, expected field name); mutation is a value or DELETE."""
    cases = []
    for section in SECTIONS:
        base, prefix, where = TABLES[section.path]
        for _, spec in specs(section.params):
            b, p, w = SPECIAL.get((section.path, spec.key), (base, prefix, where))
            name = f"{p}.{spec.key}" if p else spec.key
            for label, value in _mutations(spec):
                cases.append((f"{name} {label}", b, [*w, spec.key], value, name))
            if spec.required:
                cases.append((f"{name} deleted", b, [*w, spec.key], DELETE, name))
        unknown = f"{prefix}.bogus_key" if prefix else "bogus_key"
        cases.append((f"{unknown} unknown", base, [*where, "bogus_key"], 1.0, unknown))
    return cases


DELETE = object()
GENERATED = _generated()


def _mutate(base: str, path: list, value: object) -> dict:
    data = copy.deepcopy(_data(base))
    node = data
    for part in path[:-1]:
        node = node[part]
    if value is DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


def _check(args: list[str], field: str, out: Path, capsys) -> None:
    """Run the CLI in-process: exit 2, one stderr line naming ``field``, nothing written."""
    start = time.perf_counter()
    code = main(args)
    elapsed = time.perf_counter() - start
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert code == 2, (code, captured.err[-500:])
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err[-2000:]
    assert lines[0].startswith("humanoid-rmpc: error: ") and field in lines[0], lines[0]
    assert len(lines[0]) < 600, len(lines[0])
    assert captured.out == ""
    assert elapsed < TIME_LIMIT, elapsed
    assert not out.exists()


def _outputs(out: Path) -> list[str]:
    return [
        "--summary",
        str(out / "s.json"),
        "--plot",
        str(out / "f.png"),
        "--rrd",
        str(out / "r.rrd"),
    ]


def test_the_corpus_is_large_and_covers_every_declared_field():
    fields = {case[4] for case in GENERATED}
    declared = sum(len(specs(s.params)) for s in SECTIONS)
    assert len(GENERATED) + len(HANDWRITTEN) + len(FILES) + len(OPTIONS) >= 150
    assert len(fields) >= declared  # every declared field (and each table's unknown key)


@pytest.mark.parametrize(
    ("label", "base", "path", "value", "field"), GENERATED, ids=[c[0] for c in GENERATED]
)
def test_generated_field_mutations(tmp_path, capsys, label, base, path, value, field):
    scenario = tmp_path / f"{base}.toml"
    scenario.write_text(tomli_w.dumps(_mutate(base, path, value)), encoding="utf-8")
    out = tmp_path / "out"
    _check(["run", str(scenario), "--quiet", *_outputs(out)], field, out, capsys)


# ---- rules between fields: (id, base, overrides of the TOML dict, expected field) -------------

HANDWRITTEN = [
    ("tau does not divide T", LIPM, {"timing.tau_s": 0.003}, "timing.mpc_period_s"),
    ("sim_dt does not divide tau", LIPM, {"timing.sim_dt_s": 0.002}, "timing.tau_s"),
    ("duration not a multiple of T", LIPM, {"duration_s": 6.95}, "duration_s"),
    (
        "phase not a multiple of T",
        LIPM,
        {"plan.phases[0].duration_s": 6.95},
        "plan.phases[0].duration_s",
    ),
    (
        "walk step not a multiple of T",
        WALK,
        {"plan.walk.single_support_s": 0.75},
        "plan.walk.single_support_s",
    ),
    (
        "disturbance start off the tau grid",
        LIPM,
        {"disturbance[0].start_s": 1.0025},
        "disturbance[0].start_s",
    ),
    (
        "disturbance end off the tau grid",
        LIPM,
        {"disturbance[0].end_s": 3.0001},
        "disturbance[0].end_s",
    ),
    ("disturbance end before start", LIPM, {"disturbance[0].end_s": 0.5}, "disturbance[0].end_s"),
    (
        "constant phase without force_n or v_m",
        LIPM,
        {"disturbance[0].v_m": None},
        "disturbance[0].force_n",
    ),
    (
        "constant phase with both",
        LIPM,
        {"disturbance[0].force_n": [1.0, 0.0]},
        "disturbance[0].v_m",
    ),
    ("constant phase with a seed", LIPM, {"disturbance[0].seed": 3}, "disturbance[0].seed"),
    (
        "random phase with force_n",
        LIPM,
        {"disturbance[1].force_n": [1.0, 0.0]},
        "disturbance[1].force_n",
    ),
    (
        "walk and phases",
        WALK,
        {"plan.phases": [{"duration_s": 1.0, "support": "both"}]},
        "plan.walk",
    ),
    ("no phases", LIPM, {"plan.phases": None}, "plan.phases"),
    ("empty phases", LIPM, {"plan.phases": []}, "plan.phases"),
    ("phases not tables", LIPM, {"plan.phases": [1, 2]}, "plan.phases[0]"),
    ("disturbance not an array", LIPM, {"disturbance": 3}, "disturbance"),
    ("a table given as a number", LIPM, {"robot": 3}, "robot"),
    ("no plan", LIPM, {"plan": None}, "plan"),
    (
        "land in double support",
        LIPM,
        {"plan.phases[0].support": "both", "plan.phases[0].land": [0.0, 0.1, 0.0]},
        "plan.phases[0].land",
    ),
    (
        "desired with cop_m and margin_boundary",
        LIPM,
        {"plan.desired[0].cop_m": [0.0, 0.0]},
        "plan.desired[0].cop_m",
    ),
    (
        "desired with neither",
        LIPM,
        {"plan.desired[0].margin_boundary": None},
        "plan.desired[0].cop_m",
    ),
    (
        "zero margin direction",
        LIPM,
        {"plan.desired[0].margin_boundary": [0.0, 0.0]},
        "plan.desired[0].margin_boundary",
    ),
    ("W does not contain 0", LIPM, {"uncertainty.w_y_m": [0.01, 0.05]}, "uncertainty.w_y_m"),
    ("push_max and w_y", WALK, {"uncertainty.w_y_m": [-0.01, 0.01]}, "uncertainty.w_y_m"),
    ("W too large on y", LIPM, {"uncertainty.w_y_m": [-0.08, 0.08]}, "uncertainty.w_y_m"),
    ("W too large on x", LIPM, {"uncertainty.w_x_m": [-0.2, 0.2]}, "uncertainty.w_x_m"),
    # 60 N: beyond W_max of (26) (48.9 N) whatever 𝒩
    ("pushes too large", WALK, {"uncertainty.push_max_n": 60.0}, "uncertainty.push_max_n"),
    (
        "model error too large",
        LIPM,
        {"uncertainty.model_error_y_m": [-0.1, 0.1]},
        "uncertainty.model_error_y_m",
    ),
    ("feet too small for W", LIPM, {"robot.foot_width_m": 0.03}, "uncertainty.w_y_m"),
    (
        "desired CoP at t = 0 outside",
        LIPM,
        {"plan.desired[0].margin_boundary": None, "plan.desired[0].cop_m": [0.0, 0.06]},
        "plan.desired[0].cop_m",
    ),
    (
        "preview too long",
        LIPM,
        {"timing.mpc_period_s": 0.2, "timing.horizon": 60},
        "timing.horizon",
    ),
    (
        "preview too long by T",
        LIPM,
        {"timing.mpc_period_s": 0.5, "timing.horizon": 21},
        "timing.horizon",
    ),
    ("horizon 1000000 (hung)", LIPM, {"timing.horizon": 1_000_000}, "timing.horizon"),
    ("horizon 124 (above the cap)", LIPM, {"timing.horizon": 124}, "timing.horizon"),
    ("com height 1e50", LIPM, {"robot.com_height_m": 1e50}, "robot.com_height_m"),
    ("com height 1e-10", LIPM, {"robot.com_height_m": 1e-10}, "robot.com_height_m"),
    ("gravity 1e308", LIPM, {"robot.gravity_m_s2": 1e308}, "robot.gravity_m_s2"),
    ("duration 1e7 (hung)", LIPM, {"duration_s": 1e7}, "duration_s"),
    (
        "all weights zero",
        LIPM,
        {"mpc.cop_weight": 0.0, "mpc.com_velocity_weight": 0.0},
        "mpc.cop_weight",
    ),
    ("old plant.model key", WALK, {"plant.model": "models/none.xml"}, "plant.model"),
    ("old plant.model key with NUL", WALK, {"plant.model": "a\x00b.xml"}, "plant.model"),
    ("unknown robot", WALK, {"robot.model": "asimo"}, "robot.model"),
    ("c_z not the model's", WALK, {"robot.com_height_m": 0.9}, "robot.com_height_m"),
    ("sole not the model's", WALK, {"robot.foot_width_m": 0.12}, "robot.foot_width_m"),
    ("humanoid mass not the model's", WALK, {"robot.mass_kg": 70.0}, "robot.mass_kg"),
    ("humanoid timestep not the model's", WALK, {"timing.sim_dt_s": 0.0005}, "timing.sim_dt_s"),
    (
        "humanoid feet not at the keyframe",
        WALK,
        {"plan.left_foot": [0.0, 0.2, 0.0]},
        "plan.left_foot",
    ),
    (
        "tables nested too deep",
        LIPM,
        {"robot.a": {"a": {"a": {"a": {"a": {"a": {"a": {"a": 1}}}}}}}},
        "robot.a.a",
    ),
    ("a 900 kB value", LIPM, {"duration_s": "x" * 900_000}, "duration_s"),
    ("a 10 MB key", LIPM, {"robot." + "k" * 10_000: 1.0}, "robot.kkkk"),
    ("a key with a newline", LIPM, {"robot.a\nb": 1.0}, "robot.a b"),
    (
        "adaptation with desired-CoP overrides",
        LIPM,
        {"plan.adapt": {"enabled": True}},
        "plan.desired",
    ),
    (
        "inserted step not a multiple of T",
        STEPPING,
        {"plan.adapt.step_single_support_s": 0.55},
        "plan.adapt.step_single_support_s",
    ),
    (
        "inserted double support not a multiple of T",
        STEPPING,
        {"plan.adapt.step_double_support_s": 0.05},
        "plan.adapt.step_double_support_s",
    ),
    ("reach width from 0", STEPPING, {"plan.adapt.reach_width_m": [0.0, 0.4]}, "reach_width_m"),
    (
        "reach forward without 0",
        STEPPING,
        {"plan.adapt.reach_forward_m": [0.05, 0.3]},
        "plan.adapt.reach_forward_m",
    ),
    (
        "stance wider than the reach",
        STEPPING,
        {"plan.adapt.reach_width_m": [0.25, 0.45]},
        "plan.adapt.reach_width_m",
    ),
    (
        "planned step beyond the reach",
        WALK,
        {"plan.adapt": {"enabled": True, "reach_forward_m": [-0.3, 0.1]}},
        "plan.adapt.reach_forward_m",
    ),
]


def _set(data: dict, dotted: str, value: object) -> None:
    parts: list = []
    for part in dotted.split("."):
        if part.endswith("]"):
            key, index = part[:-1].split("[")
            parts += [key, int(index)]
        else:
            parts.append(part)
    node = data
    for part in parts[:-1]:
        node = node[part]
    if value is None:
        node.pop(parts[-1], None)
    else:
        node[parts[-1]] = value


@pytest.mark.parametrize(
    ("label", "base", "changes", "field"), HANDWRITTEN, ids=[c[0] for c in HANDWRITTEN]
)
def test_rules_between_fields(tmp_path, capsys, label, base, changes, field):
    data = copy.deepcopy(_data(base))
    for dotted, value in changes.items():
        if "\n" in dotted or len(dotted) > 1000:  # keys a dotted path cannot hold
            table, key = dotted.split(".", 1)
            data[table][key] = value
        else:
            _set(data, dotted, value)
    scenario = tmp_path / "case.toml"
    scenario.write_text(tomli_w.dumps(data), encoding="utf-8")
    out = tmp_path / "out"
    _check(["run", str(scenario), "--quiet", *_outputs(out)], field, out, capsys)


# ---- files: (id, bytes or a maker, expected field) ---------------------------------------------

TEXT = (SCENARIOS / f"{LIPM}.toml").read_text(encoding="utf-8")
FILES = [
    ("a single byte 0xff", b"\xff", "case.toml"),
    ("UTF-16", TEXT.encode("utf-16"), "case.toml"),
    ("binary", bytes(range(256)) * 4, "case.toml"),
    (
        "Latin-1 text",
        TEXT.replace("τ", "t").encode("utf-8") + "# é\n".encode("latin-1"),
        "case.toml",
    ),
    ("empty", b"", "description"),
    ("not TOML", b"duration_s = [\n", "case.toml"),
    ("arrays 500 deep", b"duration_s = " + b"[" * 500 + b"]" * 500, "case.toml"),
    ("inline tables 1000 deep", b"x = " + b"{a = " * 1000 + b"1" + b"}" * 1000, "case.toml"),
    ("tables 1000 deep", ("[" + ".".join(["a"] * 1000) + "]\nx = 1\n").encode(), "a.a.a"),
    ("over 1 MiB", TEXT.encode() + b"#" * (1 << 20), "scenario"),
    ("a duplicate key", b"duration_s = 3.0\n" + TEXT.encode(), "case.toml"),
]


@pytest.mark.parametrize(("label", "content", "field"), FILES, ids=[c[0] for c in FILES])
def test_malformed_files(tmp_path, capsys, label, content, field):
    scenario = tmp_path / "case.toml"
    scenario.write_bytes(content)
    out = tmp_path / "out"
    _check(["run", str(scenario), "--quiet", *_outputs(out)], field, out, capsys)


# ---- paths and options: (id, arguments after `run` with {tmp} and {out}, expected field) --------

OPTIONS = [
    ("missing file", ["{tmp}/missing.toml"], "missing.toml"),
    ("a directory", ["{tmp}"], "scenario"),
    ("a character device", ["/dev/null"], "scenario"),
    ("unknown shipped name", ["walk_backward"], "scenario"),
    (
        "summary in a regular file's directory",
        [LIPM, "--summary", "{tmp}/file/s.json"],
        "--summary",
    ),
    ("plot in a regular file's directory", [LIPM, "--plot", "{tmp}/file/deeper/f.png"], "--plot"),
    ("rrd is a directory", [LIPM, "--rrd", "{tmp}/dir.rrd"], "--rrd"),
    ("summary suffix", [LIPM, "--summary", "{out}/s.txt"], "--summary"),
    ("snapshot suffix", [LIPM, "--snapshot", "{out}/s.jpg"], "--snapshot"),
    ("snapshot of a LIPM run", [LIPM, "--snapshot", "{out}/s.png"], "--snapshot"),
    (
        "two outputs, one path",
        [LIPM, "--plot", "{out}/f.png", "--snapshot", "{out}/f.png"],
        "--snapshot",
    ),
    ("video suffix", [LIPM, "--video", "{out}/v.avi"], "--video"),
    ("video is a directory", [LIPM, "--video", "{tmp}/dir.mp4"], "--video"),
    ("video of a LIPM run", [LIPM, "--video", "{out}/v.mp4"], "--video"),
    ("view of a LIPM run", [LIPM, "--view"], "--view"),
    ("fps zero", [LIPM, "--video", "{out}/v.mp4", "--fps", "0"], "--fps"),
    ("fps NaN", [LIPM, "--video", "{out}/v.mp4", "--fps", "nan"], "--fps"),
    ("fps too high", [LIPM, "--video", "{out}/v.mp4", "--fps", "1e6"], "--fps"),
    ("fps not a number", [LIPM, "--video", "{out}/v.mp4", "--fps", "fast"], "--fps"),
    ("fps without a video", [LIPM, "--fps", "30"], "--fps"),
    ("speed negative", [LIPM, "--view", "--speed", "-1"], "--speed"),
    ("speed infinite", [LIPM, "--view", "--speed", "inf"], "--speed"),
    ("speed without the view", [LIPM, "--speed", "2"], "--speed"),
    ("bad scheme", [LIPM, "--scheme", "xl"], "--scheme"),
    ("bad plant", [LIPM, "--plant", "robot"], "--plant"),
    ("set without =", [LIPM, "--set", "duration_s"], "--set"),
    ("set bad path", [LIPM, "--set", "a..b=1"], "--set"),
    ("set bad value", [LIPM, "--set", "duration_s=[1,"], "--set"),
    ("set a missing element", [LIPM, "--set", "disturbance[7].seed=1"], "disturbance[7]"),
    ("set into a number", [LIPM, "--set", "duration_s.x=1"], "duration_s"),
    ("set validated like the file", [LIPM, "--set", "timing.horizon=0"], "timing.horizon"),
    ("set an unknown key", [LIPM, "--set", "mpc.schme=ol"], "mpc.schme"),
    ("set nested too deep", [LIPM, "--set", "duration_s=" + "[" * 600 + "]" * 600], "--set"),
    ("set a 10 MB value", [LIPM, "--set", "duration_s=" + "x" * 10_000_000], "duration_s"),
    ("seed negative", [LIPM, "--seed", "-1"], "--seed"),
    ("seed not an integer", [LIPM, "--seed", "1.5"], "--seed"),
    ("duration NaN", [LIPM, "--duration", "nan"], "duration_s"),
    ("duration negative", [LIPM, "--duration", "-1"], "duration_s"),
    ("duration huge", [LIPM, "--duration", "1e7"], "duration_s"),
    ("duration off the grid", [LIPM, "--duration", "2.55"], "duration_s"),
    ("duration not a number", [LIPM, "--duration", "long"], "--duration"),
    ("unknown option", [LIPM, "--fast"], "--fast"),
]


@pytest.mark.parametrize(("label", "args", "field"), OPTIONS, ids=[c[0] for c in OPTIONS])
def test_paths_and_options(tmp_path, capsys, label, args, field):
    (tmp_path / "file").write_text("a regular file")
    (tmp_path / "dir.rrd").mkdir()
    out = tmp_path / "out"
    args = [a.replace("{tmp}", str(tmp_path)).replace("{out}", str(out)) for a in args]
    _check(["run", *args, "--quiet"], field, out, capsys)


def test_an_unwritable_directory_is_refused_before_the_run(tmp_path, capsys):
    if os.geteuid() == 0:
        pytest.skip("root may write anywhere")
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    _check(
        ["run", LIPM, "--quiet", "--summary", str(locked / "s.json")],
        "--summary",
        locked / "s.json",
        capsys,
    )


@pytest.mark.parametrize(("option", "name"), [("--snapshot", "s.png"), ("--video", "v.mp4")])
def test_a_picture_without_offscreen_gl_is_refused_before_the_run(
    tmp_path, capsys, monkeypatch, option, name
):
    import mujoco

    def no_gl(*args, **kwargs):
        raise RuntimeError("no EGL display")

    monkeypatch.setattr(mujoco, "Renderer", no_gl)
    out = tmp_path / "out"
    args = ["run", WALK, "--quiet", option, str(out / name), *_outputs(out)]
    _check(args, option, out, capsys)


# ---- through a real process: a named pipe must not hang, encodings, deep nesting ---------------


def _cli(*args: str, cwd: Path) -> tuple[subprocess.CompletedProcess, float]:
    start = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-m", "humanoid_rmpc.app.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=60,
    )
    return out, time.perf_counter() - start


@pytest.mark.parametrize(
    ("label", "make", "field"),
    [
        ("named pipe", lambda p: os.mkfifo(p), "scenario"),
        ("a single byte 0xff", lambda p: p.write_bytes(b"\xff"), "case.toml"),
        ("UTF-16", lambda p: p.write_bytes(TEXT.encode("utf-16")), "case.toml"),
        (
            "arrays 500 deep",
            lambda p: p.write_bytes(b"a = " + b"[" * 500 + b"]" * 500),
            "case.toml",
        ),
    ],
    ids=["named pipe", "0xff", "UTF-16", "arrays 500 deep"],
)
def test_in_a_real_process(tmp_path, label, make, field):
    scenario = tmp_path / "case.toml"
    make(scenario)
    out = tmp_path / "out"
    result, elapsed = _cli("run", str(scenario), "--summary", str(out / "s.json"), cwd=tmp_path)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr
    assert len(lines) == 1 and field in lines[0] and "Traceback" not in result.stderr, result.stderr
    assert elapsed < TIME_LIMIT, elapsed
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]
