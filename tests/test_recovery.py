"""The momentum-recovery trigger (:mod:`humanoid_rmpc.sim.recovery`): when the whole-body QP
prices L̇ low, beyond W."""

from __future__ import annotations

import numpy as np
import pytest

from humanoid_rmpc import api
from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.control.force_prediction import ForcePrediction
from humanoid_rmpc.plan.contacts import ContactTargets, FootTarget, standing_foot
from humanoid_rmpc.sim.plant import TickCommand
from humanoid_rmpc.sim.recovery import RecoveryTrigger

T = 0.1  # [s] the MPC period


@pytest.fixture(scope="module")
def setup():
    return build_setup(api.load("walk_push_stepping", plant="lipm"))


LIFTED = FootTarget(np.zeros(3), np.zeros(3), np.zeros(3), 0.0, 0.0, 0.0, False, 0.0)


def command(beyond_w: bool = False) -> TickCommand:
    foot = standing_foot(np.zeros(3))
    return TickCommand(
        cop=np.zeros(2),
        cop_reference=np.zeros(2),
        com_reference=np.zeros(2),
        com_velocity_reference=np.zeros(2),
        com_height=0.8,
        omega=3.5,
        contacts=ContactTargets(foot, foot),
        beyond_w=beyond_w,
    )


def error_on_the_tube(setup, scale: float) -> np.ndarray:
    """A tracking error (c per axis) at ``scale`` times the tube's boundary along x."""
    e = np.array([[1e-3, 0.0], [0.0, 0.0]])
    return e * scale / setup.margins.tube_gauge(e)


def trigger(setup, mode: str) -> RecoveryTrigger:
    s = setup.scenario
    bound = ForcePrediction(setup.margins.W, s.robot.mass, setup.omega)
    return RecoveryTrigger(mode, push_bound=bound, tube=setup.margins, period=T)


def test_tube_recovers_outside_the_tube_for_at_least_a_period(setup):
    """Inside the tube or on its edge (gauge ≤ 1.05): nominal; beyond: recovering, on one sole
    for one MPC period after the last tick outside (a period's reference reset puts the error
    back on the edge while the push goes on), on both soles only while outside."""
    r = trigger(setup, "tube")
    c, zero = command(), np.zeros(3)
    one_sole = ContactTargets(c.contacts.left, LIFTED)
    com = np.zeros(3)
    for scale in (0.5, 1.0, 1.049):
        com[:2] = error_on_the_tube(setup, scale)[:, 0]
        assert not r(0.0, c, one_sole, zero, com, zero)
    com[:2] = error_on_the_tube(setup, 1.0)[:, 0]
    assert not r(0.4, c, c.contacts, zero, com, zero)  # on both soles, on the edge
    com[:2] = error_on_the_tube(setup, 1.051)[:, 0]
    assert r(0.5, c, c.contacts, zero, com, zero)  # on both soles, outside
    com[:2] = 0.0
    assert not r(0.505, c, c.contacts, zero, com, zero)  # back inside: not held on both soles
    com[:2] = error_on_the_tube(setup, 1.051)[:, 0]
    assert r(1.0, c, one_sole, zero, com, zero)
    com[:2] = 0.0  # back inside
    assert r(1.0 + T - 0.005, c, one_sole, zero, com, zero)
    assert not r(1.0 + T, c, one_sole, zero, com, zero)
    assert r(2.0, command(beyond_w=True), c.contacts, zero, com, zero)  # adaptation left the plan


def test_the_modes_decide_as_documented(setup):
    """off: never; adapted: only where adaptation left the planned footsteps; push: also on one
    sole with the force estimate more than 5 N beyond W (not on both soles); without a tube
    (no footstep adaptation) ``tube`` is ``adapted``."""
    c, zero = command(), np.zeros(3)
    far = np.zeros(3)
    far[:2] = error_on_the_tube(setup, 3.0)[:, 0]
    f_max = setup.margins.W.support(np.array([1.0, 0.0])) * setup.scenario.robot.mass
    force = np.array([f_max * setup.omega**2 + 10.0, 0.0, 0.0])  # [N] 10 N beyond W along x
    one_sole = ContactTargets(c.contacts.left, LIFTED)
    off, adapted, push = (trigger(setup, m) for m in ("off", "adapted", "push"))
    assert not off(0.0, command(beyond_w=True), one_sole, force, far, zero)
    assert adapted(0.0, command(beyond_w=True), c.contacts, zero, zero, zero)
    assert not adapted(0.0, c, one_sole, force, far, zero)
    assert push(0.0, c, one_sole, force, zero, zero)
    assert not push(0.0, c, c.contacts, force, zero, zero)  # on both soles
    assert not push(0.0, c, one_sole, 0.5 * force, zero, zero)
    s = setup.scenario
    bound = ForcePrediction(setup.margins.W, s.robot.mass, setup.omega)
    no_tube = RecoveryTrigger("tube", push_bound=bound, tube=None, period=T)
    assert not no_tube(0.0, c, one_sole, force, far, zero)
    with pytest.raises(ValueError, match="unknown momentum recovery"):
        RecoveryTrigger("sometimes")
