"""The whole-body QP's optional DAQP backend gives ProxSuite's answers (the default solver)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from test_wbc import COM_HEIGHT, OMEGA, check_solution, make_wbc, sole_positions

from humanoid_rmpc.control.wbc import WbcConfig
from humanoid_rmpc.plan.contacts import ContactTargets, FootTarget, standing_foot
from humanoid_rmpc.robot.loading import load_robot

TORQUE_RESOLUTION = 1e-3  # [N·m] (and [N] on the wrenches): 1.8 µm of CoP on the 58 kg robot


@pytest.fixture(scope="module")
def robot():
    return load_robot()


def test_daqp_and_proxsuite_agree_along_a_sequence_of_supports(robot):
    """A swaying, stepping sequence: double support, the right sole lifting, double support
    again, with pushes; DAQP's torques and wrenches equal ProxSuite's to the torque resolution,
    and both satisfy every hard constraint (checked on the ticks without a push)."""
    prox = make_wbc(robot)
    daqp = make_wbc(robot, WbcConfig(solver="daqp"))
    rng = np.random.default_rng(5)
    q, v = robot.stand_q.copy(), np.zeros(robot.nv)
    prox.update(q, v)
    feet = sole_positions(prox)
    both = ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"]))
    worst = 0.0
    for tick in range(60):
        v[6:] = 0.9 * v[6:] + 0.05 * rng.standard_normal(robot.nv - 6)
        q = pin.integrate(robot.pin_model, q, 0.005 * v)
        contacts = both
        if 20 <= tick < 40:  # the right sole lifts 4 mm
            lift = feet["right"] + np.array([0.0, 0.0, 0.004])
            swing = FootTarget(lift, np.zeros(3), np.zeros(3), 0.0, 0.0, 0.0, False, 0.0)
            contacts = ContactTargets(standing_foot(feet["left"]), swing)
        push = rng.uniform(-30.0, 30.0, 3) * [1, 1, 0] if tick % 10 < 5 else np.zeros(3)  # [N]
        results = []
        for wbc in (prox, daqp):
            wbc.update(q, v)
            wbc.external_force[:] = push
            cop = (
                wbc.terms.com[:2] + 0.01 * np.sin(tick / 5.0)
                if contacts is both
                else feet["left"][:2].copy()
            )
            sol = wbc.compute(cop, COM_HEIGHT, OMEGA, contacts, 0.005)
            if not push.any():  # (check_solution's dynamics carry no external force)
                check_solution(wbc, sol, contacts)
            results.append(sol)
        a, b = results
        worst = max(worst, np.abs(a.joint_torques - b.joint_torques).max())
        np.testing.assert_allclose(a.joint_torques, b.joint_torques, atol=TORQUE_RESOLUTION)
        np.testing.assert_allclose(a.wrenches, b.wrenches, atol=TORQUE_RESOLUTION)
    assert worst > 0.0  # two solvers, not one answer copied


def test_unknown_solver_is_refused(robot):
    with pytest.raises(ValueError, match="solver"):
        make_wbc(robot, WbcConfig(solver="osqp"))


def test_a_full_body_run_with_daqp_is_the_proxsuite_run():
    """``[plant] wbc_solver = "daqp"``: walk_forward's first 2 s (a double support, two steps,
    pushes in W) walk the same path as with ProxSuite: the measured CoP within 10 µm and the
    CoM within 1 µm at every tick (measured: 6e-8 m and 1e-10 m; the two solvers' answers
    differ by their tolerances, which the closed loop carries on)."""
    from humanoid_rmpc import api
    from humanoid_rmpc.app.controller import build_setup
    from humanoid_rmpc.app.runner import make_plant, run
    from humanoid_rmpc.control.wbc_daqp import DaqpDenseQp

    runs, plants = [], []
    for solver in ("proxsuite", "daqp"):
        setup = build_setup(api.load("walk_forward", [f"plant.wbc_solver={solver}"], duration=2.0))
        plants.append(make_plant(setup))
        runs.append(run(setup, plants[-1]))
    assert all(r.completed for r in runs)
    assert isinstance(plants[1].wbc.qp, DaqpDenseQp)
    assert not isinstance(plants[0].wbc.qp, DaqpDenseQp)
    a, b = (r.log for r in runs)
    np.testing.assert_allclose(b["cop"], a["cop"], atol=1e-5, rtol=0)
    np.testing.assert_allclose(b["com"], a["com"], atol=1e-6, rtol=0)


def test_scenarios_offer_exactly_the_whole_body_solvers_there_are():
    """``[plant] wbc_solver`` lists the backends of the whole-body QP (kept apart so that reading
    a scenario does not import the solvers)."""
    from humanoid_rmpc.control.wbc_support import SOLVERS
    from humanoid_rmpc.scenario.sections.plant import WBC_SOLVERS

    assert WBC_SOLVERS == SOLVERS == ("proxsuite", "daqp")
