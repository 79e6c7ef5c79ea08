"""Per-tick costs of the humanoid plant: model update, QP build, QP solve, MuJoCo, real-time factor.

Runs the standing robot with a CoM reference swaying ±3 cm laterally (so the QP's active set and
the contact forces change), closing the loop with the dead-beat tracking law at τ = 5 ms. Prints
medians and 90th percentiles in µs per tick and the real-time factor of the whole plant loop on
one core. Usage: ``python benchmarks/bench_wbc.py [seconds] [proxsuite|daqp]``.
"""

from __future__ import annotations

import sys
import time

import mujoco
import numpy as np

from humanoid_rmpc.control.wbc import WbcConfig
from humanoid_rmpc.plan.contacts import ContactTargets, standing_foot
from humanoid_rmpc.robot.contact import measured_cop
from humanoid_rmpc.robot.loading import load_robot
from humanoid_rmpc.sim.humanoid_plant import HumanoidPlant, HumanoidPlantConfig
from humanoid_rmpc.sim.plant import TickCommand
from humanoid_rmpc.theory.invariant import deadbeat_gain
from humanoid_rmpc.theory.lipm import GRAVITY

COM_HEIGHT = 0.80  # [m]
OMEGA = float(np.sqrt(GRAVITY / COM_HEIGHT))  # [1/s]
TAU = 0.005  # [s]
K = deadbeat_gain(OMEGA, TAU)  # (22)


def reference(t: float, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lateral sway of 3 cm at 0.4 Hz: (c, ċ, c̈)."""
    w = 2 * np.pi * 0.4
    a = np.array([0.0, 0.03])
    return centre + a * np.sin(w * t), a * w * np.cos(w * t), -a * w**2 * np.sin(w * t)


def tick_command(meas, centre, contacts) -> TickCommand:
    c, cd, cdd = reference(meas.time, centre)
    p_ref = c - cdd / OMEGA**2
    cop = p_ref + K[0] * (meas.com[:2] - c) + K[1] * (meas.com_velocity[:2] - cd)
    return TickCommand(cop, p_ref, c, cd, COM_HEIGHT, OMEGA, contacts)


def main(seconds: float = 10.0, solver: str = "proxsuite") -> None:
    robot = load_robot()
    plant = HumanoidPlant(robot, HumanoidPlantConfig(wbc=WbcConfig(solver=solver)))
    d, m = plant.data, plant.model
    feet = {s: d.site_xpos[robot.sole_site_ids[s]].copy() for s in ("left", "right")}
    centre = 0.5 * (feet["left"][:2] + feet["right"][:2])
    contacts = ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"]))
    wbc = plant.wbc
    ticks = int(round(seconds / TAU))
    names = [
        "state conversion",
        "model update (Pinocchio)",
        "QP build",
        f"QP solve + torques ({solver})",
        "ctrl",
        "MuJoCo steps (5 x 1 ms)",
        "measured CoP",
        "WBC tick",
    ]
    cost = {n: np.zeros(ticks) for n in names}
    clock = time.perf_counter
    meas = plant.measure()
    # Instrumented loop: the same calls as HumanoidPlant.step, timed one by one.
    for i in range(ticks):
        cmd = tick_command(meas, centre, contacts)
        t0 = clock()
        wbc.build(cmd.cop, cmd.com_height, cmd.omega, cmd.contacts)
        t1 = clock()
        sol = wbc.solve()  # the torques are the solve's product (the torque-row check)
        t2 = clock()
        plant.state.write_torques(sol.joint_torques)
        t3 = clock()
        for _ in range(plant.substeps):
            mujoco.mj_step(m, d)
        t4 = clock()
        q, v = plant.state.read()
        t5 = clock()
        wbc.update(q, v)
        t6 = clock()
        contact = measured_cop(m, d, robot)
        t7 = clock()
        meas = type(meas)(
            d.time, wbc.terms.com.copy(), wbc.terms.com_velocity.copy(), contact.cop, False
        )
        for name, dt in zip(
            names[:7],
            (t5 - t4, t6 - t5, t1 - t0, t2 - t1, t3 - t2, t4 - t3, t7 - t6),
            strict=True,
        ):
            cost[name][i] = dt
        cost["WBC tick"][i] = (t6 - t4) + (t3 - t0)
    print(f"per-tick costs over {ticks} ticks ({seconds:.0f} s simulated, {solver}), µs:")
    print(f"  {'':28s} {'median':>8s} {'p90':>8s}")
    for name in names:
        us = cost[name] * 1e6
        print(f"  {name:28s} {np.median(us):8.1f} {np.percentile(us, 90):8.1f}")
    print("  (WBC tick = state conversion + model update + QP build + QP solve + torques)")

    # Plain loop through the Plant interface, tracking law included: the real-time factor.
    plant.reset(robot.stand_qpos)
    meas = plant.measure()
    start = clock()
    for _ in range(ticks):
        meas = plant.step(tick_command(meas, centre, contacts), np.zeros(2))
    wall = clock() - start
    print(
        f"plant loop: {seconds:.1f} s simulated in {wall:.2f} s wall: "
        f"{seconds / wall:.1f}x real time ({wall / ticks * 1e6:.0f} µs per tick), "
        f"fell={meas.fell}, failed QPs={plant.stats.failed_solves}, "
        f"QP iterations mean {plant.stats.qp_iterations / ticks:.1f} "
        f"max {plant.stats.max_qp_iterations}"
    )


if __name__ == "__main__":
    args = sys.argv[1:]
    main(float(args[0]) if args else 10.0, args[1] if len(args) > 1 else "proxsuite")
