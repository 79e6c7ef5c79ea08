"""A full-body run to count under valgrind: deterministic instruction counts whatever the load.

Usage (instructions of the whole process, imports and setup included):

    valgrind --tool=callgrind --callgrind-out-file=/dev/null \\
        python benchmarks/count_loop.py [SCENARIO] [SECONDS]

(default walk_forward, 4 s, RCL). The difference between two durations (e.g. 4 s and 2 s) is
the loop's own count for the simulated time between them. Wall-clock timings on a shared
machine vary with its load; these counts do not, so they give before/after ratios of the same
code paths (the instruction mix of compiled solvers and of the interpreter differ, so a ratio
of counts is not a ratio of times). valgrind 3.19 cannot run MuJoCo 4.2's ``libmujoco`` (an AVX
instruction in ``mj_collision``): the process dies with SIGILL at the first step and valgrind
still prints a count, so check that the script printed its result line.
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("OMP_NUM_THREADS", "1")

from humanoid_rmpc import api  # noqa: E402

if __name__ == "__main__":
    args = sys.argv[1:]
    name = args[0] if args else "walk_forward"
    seconds = float(args[1]) if len(args) > 1 else 4.0
    run = api.simulate(api.load(name, duration=seconds, scheme="rcl"))
    margin = run.summary["cop_min_margin_m"]
    print(f"{name} {seconds:g} s: {run.summary['stop_reason']}, CoP margin {margin} m")
