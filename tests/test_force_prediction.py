"""The MPC with the external force it predicts (``[mpc] force_prediction = "beyond_w"``): the
part of the estimate beyond W and nothing else; the QP against the physical condensed QP (the
dynamics forced by the push, the CoPs in the unmoved polygons); the footstep QP with the same
force; and in the closed loop: nothing changes within W, the tube holds under a sustained push
beyond W, and a sustained lateral push of 1.6 f_max is survived by stepping."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from condensed_mpc import condensed_qp, condensed_solution
from conftest import lipm_walk_data

from humanoid_rmpc import api
from humanoid_rmpc.app.controller import build_mpc, build_setup
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.app.stepping import FootstepAdapter
from humanoid_rmpc.control.footstep_mpc import FootstepInput
from humanoid_rmpc.control.force_prediction import ForcePrediction
from humanoid_rmpc.control.qp import make_backend
from humanoid_rmpc.scenario.schema import parse_scenario
from humanoid_rmpc.theory.lipm import lipm_matrices, natural_frequency
from humanoid_rmpc.theory.margins import push_disc, uncertainty_box

MASS, OMEGA = 58.0, natural_frequency(0.8, 9.81)


@pytest.mark.parametrize(
    "W", [push_disc(35.6, MASS, OMEGA), uncertainty_box((-0.02, 0.02), (-0.05, 0.05))]
)
def test_the_prediction_is_the_part_of_the_estimate_beyond_w(W):
    """v̂_b = v̂ − Π_W(v̂): zero for a force inside W; otherwise what is left, v̂ − v̂_b, lies on
    the boundary of W and is W's nearest point to v̂ (⟨v̂_b, w − (v̂ − v̂_b)⟩ ≤ 0 for every
    vertex w), so the disturbance the tube still sees is in W."""
    predict = ForcePrediction(W, MASS, OMEGA)
    rng = np.random.default_rng(3)
    forces = rng.uniform(-90.0, 90.0, size=(400, 2))
    inside = outside = 0
    for f in forces:
        v = -f / (MASS * OMEGA**2)
        offset = predict.offset(f)
        if W.contains(v):
            inside += 1
            assert not offset.any()
            continue
        outside += 1
        kept = v - offset
        assert W.contains(kept, tol=1e-12)
        assert abs(W.signed_distance(kept)) < 1e-12  # on the boundary
        assert np.all((W.vertices() - kept) @ offset <= 1e-12)
        np.testing.assert_allclose(predict.force(offset) + (-(MASS * OMEGA**2) * kept), f)
    assert inside >= 10 and outside >= 200


def test_how_far_beyond_w_a_force_lies():
    """``beyond``: |mω² v̂_b| [N], zero inside W; for the disc W of f_max, |f| − f_max along a
    face normal of its circumscribed polygon; for W a single point (no push designed for), |f|
    (a degenerate polygon: its repeated vertices have zero-length edges)."""
    W = push_disc(35.6, MASS, OMEGA)
    predict = ForcePrediction(W, MASS, OMEGA)
    assert predict.beyond(np.array([30.0, 0.0])) == 0.0
    normal = W.H[0] / np.linalg.norm(W.H[0])  # a face's outward normal, in CoP terms
    face = W.h[0] / np.linalg.norm(W.H[0]) * MASS * OMEGA**2  # [N] its distance, as a force
    force = -(face + 12.0) * normal  # v = −f/(mω²) points along the normal
    assert predict.beyond(force) == pytest.approx(12.0, abs=1e-9)
    point = ForcePrediction(uncertainty_box((0.0, 0.0), (0.0, 0.0)), MASS, OMEGA)
    assert point.beyond(np.array([3.0, -4.0])) == pytest.approx(5.0, abs=1e-9)
    # inside W's inscribed disc it skips the projection: the same value everywhere
    rng = np.random.default_rng(5)
    for f in rng.uniform(-45.0, 45.0, size=(300, 2)):
        exact = float(np.hypot(*predict.force(predict.offset(f))))
        assert predict.beyond(f) == pytest.approx(exact, abs=1e-12)


def test_the_prediction_is_held_over_the_horizon():
    """v̂_b at every step and at the end, each period anew; nothing inside W."""
    predict = ForcePrediction(push_disc(35.6, MASS, OMEGA), MASS, OMEGA, N)
    out = predict.horizon_offsets(np.array([0.0, 80.0]))
    np.testing.assert_array_equal(out, np.tile(predict.offset(np.array([0.0, 80.0])), (N + 1, 1)))
    assert out[0, 1] < -0.05 and predict.horizon_offsets(np.array([20.0, 0.0])) is None


def test_a_delayed_prediction_starts_once_the_estimate_has_stayed_beyond_w():
    """With ``after`` = 0.3 s and a period of 0.1 s: nothing at the first four period starts
    the estimate lies beyond W (0, 0.1, 0.2 s after the first), the held v̂_b from 0.3 s on;
    back inside W it stops, and a new push beyond W waits again."""
    predict = ForcePrediction(push_disc(35.6, MASS, OMEGA), MASS, OMEGA, N, after=0.3)
    push, calm = np.array([0.0, 80.0]), np.array([20.0, 0.0])
    held = np.tile(predict.offset(push), (N + 1, 1))
    times = 1.0 + 0.1 * np.arange(12)  # period starts [s] with the period grid's round-off
    out = [predict.horizon_offsets(push, t) for t in times[:6]]
    assert all(o is None for o in out[:3])
    for o in out[3:]:
        np.testing.assert_array_equal(o, held)
    assert predict.horizon_offsets(calm, times[6]) is None
    assert all(predict.horizon_offsets(push, t) is None for t in times[7:10])
    np.testing.assert_array_equal(predict.horizon_offsets(push, times[10]), held)


def test_a_push_shorter_than_the_delay_is_the_run_without_prediction():
    """push_recovery_stepping standing on the LIPM, fixed feet, 30 N (beyond W: 20 N) for 0.25 s
    from 1.05 s: with the prediction delayed by 0.3 s it is never predicted, and the run is the
    run without prediction, tick for tick; held for 1 s, the same push is predicted from the
    fourth period start beyond W on (1.4 s) until the estimate is back inside W (2.1 s)."""
    push = ["disturbance[0].start_s=1.05", "disturbance[0].force_n=[0.0, 30.0]"]
    push += ["plan.adapt.enabled=false"]
    short = [*push, "disturbance[0].end_s=1.3"]
    delayed = ["mpc.force_prediction=beyond_w", "mpc.force_prediction_after_s=0.3"]
    plain = run(  # tick by tick, as the run with prediction (the closed form rounds apart)
        build_setup(api.load("push_recovery_stepping", short, plant="lipm", duration=2.5)),
        closed_form=False,
    )
    late = _lipm("push_recovery_stepping", [*short, *delayed], 2.5)
    assert np.abs(late.log["push"]).max() == pytest.approx(30.0)
    assert not np.asarray(late.log["mpc_force_offset"]).any()
    for key in ("com", "com_velocity", "cop", "reference", "cop_reference"):
        np.testing.assert_array_equal(late.log[key], plain.log[key], err_msg=key)
    held = _lipm("push_recovery_stepping", [*push, "disturbance[0].end_s=2.05", *delayed], 2.5)
    offsets = np.asarray(held.log["mpc_force_offset"])
    predicted = np.asarray(held.log["mpc_time"])[np.abs(offsets).max(axis=1) > 0.0]
    # beyond W at the period starts 1.1 … 2.0 s (the estimate is of the last tick), predicted
    # from 1.1 + 0.3 s on
    np.testing.assert_allclose(predicted, np.arange(1.4, 2.05, 0.1), atol=1e-9)


def _walk(scenario_data, scheme="rcl", **adapt):
    """:func:`conftest.lipm_walk_data`'s setup (W for 20 N: soles wide enough to shift)."""
    return build_setup(parse_scenario(lipm_walk_data(scenario_data, scheme, **adapt)))


N = 16  # walk_forward's horizon


def _held(offset, steps=N + 1):
    """v̂_b per step (N + 1, 2): ``offset`` for the first ``steps``, zero after."""
    out = np.zeros((N + 1, 2))
    out[:steps] = offset
    return out


# CoP-equivalent offsets v̂_b [m] per step (a force beyond W along −y held over the horizon,
# along +x for 3 steps, and both ways for 8)
OFFSETS = [_held([0.0, -0.004]), _held([0.006, 0.0], 3), _held([-0.003, 0.003], 8)]


@pytest.mark.parametrize("scheme", ["ol", "cl", "rcl"])
@pytest.mark.parametrize("offset", OFFSETS, ids=["y held", "x for 3 steps", "xy for 8 steps"])
def test_the_qp_with_a_predicted_force_is_the_physical_condensed_qp(
    scenario_data, lipm_walk_inputs, scheme, offset
):
    """Solved in the effective CoP, the QP must equal the condensed QP written physically (the
    states forced by p^j + v̂_b^j, p in the unmoved tightened polygons, ξ^N − v̂_b^N in the
    terminal one); its predicted states follow (9) forced by p_ref + v̂_b, and its CoPs are in
    the polygons themselves."""
    setup = _walk(scenario_data, scheme)
    mpc = build_mpc(setup)
    mpc.on_infeasible = "fail"
    A, B = lipm_matrices(setup.omega, setup.scenario.timing.mpc_period)
    solved = 0
    for data in lipm_walk_inputs[5:80:6]:
        data = replace(data, force_offset=offset)
        H, g, C, lo, hi = condensed_qp(mpc, data)
        try:
            z = make_backend("daqp", *C.shape[::-1]).solve(H, g, C, lo, hi).z
        except Exception:  # the physical QP infeasible: then so must the effective one be
            with pytest.raises(Exception):  # noqa: B017 (MpcInfeasible or SolverError)
                mpc.solve(data)
            continue
        cop, x0 = condensed_solution(mpc, data, z)
        sol = mpc.solve(data)
        solved += 1
        np.testing.assert_allclose(sol.cop_reference, cop, atol=1e-7)
        np.testing.assert_allclose(sol.initial_reference, x0, atol=1e-7)
        for j, polygon in enumerate(data.polygons):
            assert np.all(polygon.H @ sol.cop_reference[j] <= polygon.h + 1e-7)
            np.testing.assert_allclose(
                sol.predicted[j + 1],
                sol.predicted[j] @ A.T + np.outer(sol.cop_reference[j] + offset[j], B),
                atol=1e-12,
            )
    assert solved >= 8


def test_the_footstep_qp_predicts_the_same_force(scenario_data, lipm_walk_inputs):
    """With every footstep frozen the footstep QP under a predicted force is the fixed QP under
    it (to roundoff); with footsteps free, its CoPs lie in the soles it places (sole frame,
    real coordinates), its landings in reach, and its prediction follows the forced LIPM."""
    frozen = FootstepAdapter(_walk(scenario_data, freeze_s=2.0))
    free = FootstepAdapter(_walk(scenario_data, freeze_s=0.2))
    setup = free.setup
    A, B = lipm_matrices(setup.omega, setup.scenario.timing.mpc_period)
    with_variables = 0
    for k, data in enumerate(lipm_walk_inputs[:80:4]):
        t = 0.1 * 4 * k
        offset = _held([0.002, -0.005], 1 + k % (N + 1))
        hz = frozen.builder.build(frozen.plan, t)
        assert not hz.variables
        step = frozen.stepper.solve(FootstepInput(data.state, data.reference_state, hz, offset))
        fixed = frozen.fixed.solve(replace(data, force_offset=offset))
        np.testing.assert_allclose(step.cop_reference, fixed.cop_reference, atol=1e-9)
        hz = free.builder.build(free.plan, t)
        sol = free.stepper.solve(FootstepInput(data.state, data.reference_state, hz, offset))
        if not hz.variables or sol.relaxed:
            continue
        with_variables += 1
        where = dict(zip(hz.variables, sol.footsteps, strict=True))
        for j, support in enumerate(hz.steps):
            points = [where.get(i, hz.placements[i].position) for i in support.placements]
            anchor = sum(w * p for w, p in zip(support.weights, points, strict=True))
            p = sol.cop_reference[j] - (anchor if support.relative else 0.0)
            assert np.all(support.polygon.H @ p <= support.polygon.h + 1e-7)
            np.testing.assert_allclose(
                sol.predicted[j + 1],
                sol.predicted[j] @ A.T + np.outer(sol.cop_reference[j] + offset[j], B),
                atol=1e-12,
            )
        for i, f in where.items():
            placement = hz.placements[i]
            normals, lo, hi = placement.reach
            stance = where.get(placement.stance, hz.placements[placement.stance].position)
            assert np.all(normals @ (f - stance) >= lo - 1e-7)
            assert np.all(normals @ (f - stance) <= hi + 1e-7)
    assert with_variables >= 10


def _lipm(name, overrides, duration):
    return run(build_setup(api.load(name, overrides, plant="lipm", duration=duration)))


def test_within_w_the_prediction_changes_nothing():
    """walk_forward's random pushes stay in W: v̂_b = 0 every period, and the run with the
    prediction is the run without it, tick for tick (both tick by tick)."""
    plain = run(
        build_setup(api.load("walk_forward", [], plant="lipm", duration=6.0)), closed_form=False
    )
    predicted = _lipm("walk_forward", ["mpc.force_prediction=beyond_w"], 6.0)
    assert plain.completed and predicted.completed
    assert np.abs(predicted.log["push"]).max() > 20.0  # pushed, inside W
    assert not np.asarray(predicted.log["mpc_force_offset"]).any()
    for key in ("com", "com_velocity", "cop", "reference", "cop_reference"):
        np.testing.assert_array_equal(predicted.log[key], plain.log[key], err_msg=key)


def test_under_a_sustained_push_beyond_w_the_error_stays_in_the_tube():
    """Standing (push_recovery_stepping, W for 20 N, fixed feet), pushed with 30 N along y
    from t = 1.0 s for 2 s. Without prediction the tracking error leaves Z (the push is beyond
    W); with it, the disturbance left to the tube, v − v̂_b, is in W, so from the second period
    of the push on (the first is not yet predicted: the estimate is of the last tick) the
    gauge of x − x_ref stays ≤ 1, as the paper's invariance argument says."""
    push = ["disturbance[0].start_s=1.0", "disturbance[0].end_s=3.0"]
    push += ["disturbance[0].force_n=[0.0, 30.0]", "plan.adapt.enabled=false"]
    plain = _lipm("push_recovery_stepping", push, 3.5)
    predicted = _lipm("push_recovery_stepping", [*push, "mpc.force_prediction=beyond_w"], 3.5)
    t = predicted.log["time"]
    held = (t >= 1.2) & (t < 3.0)
    assert plain.log["tube_gauge"][held].max() > 1.1
    assert predicted.log["tube_gauge"][held].max() <= 1.0 + 1e-9
    assert not predicted.log["mpc_relaxed"].any()
    offsets = np.asarray(predicted.log["mpc_force_offset"])
    force = ForcePrediction(predicted.setup.margins.W, MASS, predicted.setup.omega).force(offsets)
    periods = np.asarray(predicted.log["mpc_time"])
    during = (periods > 1.05) & (periods < 3.05)  # the estimate is of the last tick
    np.testing.assert_allclose(force[during], [[0.0, 10.0]] * during.sum(), atol=1e-9)
    assert not force[~during].any()  # 30 N less W (20 N): 10 N predicted, and only then


SUSTAINED = [
    "disturbance[0].start_s=4.045",
    "disturbance[0].end_s=5.045",
    "disturbance[0].force_n=[0.0, -80.0]",
]


def test_a_sustained_lateral_push_of_1_6_f_max_is_survived_on_the_lipm():
    """walk_push_stepping on a LIPM whose CoP saturates on 𝒫, pushed to the right with 80 N
    for 1 s (1.6 f_max) in the left swing: adapted footsteps alone lose it (the capture point
    outruns every re-plan: the MPC plans for v ∈ W around zero); adapted with the force
    predicted, the steps go out under the push and the walk goes on."""
    base = ["plant.cop_saturation=true", *SUSTAINED]
    alone = _lipm("walk_push_stepping", base, 9.0)
    assert alone.diverged_time is not None
    predicted = _lipm("walk_push_stepping", [*base, "mpc.force_prediction=beyond_w"], 9.0)
    assert predicted.completed and predicted.diverged_time is None, predicted.stop_reason
    assert predicted.adaptation.events
    assert np.asarray(predicted.log["mpc_force_offset"])[:, 1].max() > 0.05  # v̂_b along +y
