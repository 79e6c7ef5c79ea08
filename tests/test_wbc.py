"""The whole-body QP on the HRP-2-like model: dynamics, KKT, contact cone, torque limits, tasks."""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
import proxsuite
import pytest
from scipy.optimize import linprog

from humanoid_rmpc.control.qp_proxsuite import NO_BOUND, DenseQp, ProxQpSettings
from humanoid_rmpc.control.wbc import (
    CONE_ROWS,
    WRENCH_SCALE,
    WbcConfig,
    WholeBodyController,
    contact_cone,
)
from humanoid_rmpc.control.wbc_tasks import RobotTerms, find_frame
from humanoid_rmpc.errors import SolverError
from humanoid_rmpc.plan.contacts import ContactTargets, FootTarget, standing_foot
from humanoid_rmpc.robot.loading import load_robot

GRAVITY = 9.81  # [m/s²]
COM_HEIGHT = 0.80  # [m]
OMEGA = np.sqrt(GRAVITY / COM_HEIGHT)  # [1/s]


@pytest.fixture(scope="module")
def robot():
    return load_robot()


def make_wbc(robot, config: WbcConfig | None = None, torque_limits=None) -> WholeBodyController:
    pm = robot.pin_model
    terms = RobotTerms(
        pm,
        robot.sole_frame_ids,
        find_frame(pm, "pelvis"),
        find_frame(pm, "torso"),
        joint_damping=robot.dof_damping,
    )
    limits = robot.torque_limits if torque_limits is None else torque_limits
    upper = np.array([not any(w in n for w in ("hip", "knee", "ankle")) for n in robot.joint_names])
    return WholeBodyController(
        terms,
        robot.stand_q,
        limits,
        robot.sole_half_extents,
        config,
        joint_limits=(robot.joint_lower, robot.joint_upper),
        upper_body=upper,
    )


def sole_positions(wbc: WholeBodyController) -> dict[str, np.ndarray]:
    return {s: wbc.terms.frames[s].position.copy() for s in ("left", "right")}


def perturbed_state(robot, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = robot.stand_q.copy()
    q[7:] += 0.05 * rng.standard_normal(robot.nv - 6)  # [rad]
    v = 0.3 * rng.standard_normal(robot.nv)  # [rad/s], [m/s]
    return q, v


def check_solution(wbc: WholeBodyController, sol, contacts: ContactTargets) -> None:
    """Every hard constraint of the QP, re-evaluated on the model terms (not on the QP's data)."""
    t, cfg = wbc.terms, wbc.config
    # Full dynamics: M q̈ + h = Sᵀτ + Σ Jᵀλ, all nv rows (the 6 base rows are the QP's equality).
    generalised = t.inertia @ sol.joint_accelerations + t.bias
    for k, side in enumerate(("left", "right")):
        generalised -= t.frames[side].jacobian.T @ sol.wrenches[k]
    generalised[6:] -= sol.joint_torques
    assert np.max(np.abs(generalised)) < 1e-6  # [N], [N·m]
    assert np.all(np.abs(sol.joint_torques) <= wbc.torque_max * (1 + 1e-9) + 1e-7)
    cone = contact_cone(cfg.friction, *wbc.half_extents)
    for k, side in enumerate(("left", "right")):
        foot, frame, w = contacts.foot(side), t.frames[side], sol.wrenches[k]
        if not foot.in_contact:
            assert np.all(w == 0.0)
            continue
        rows = cone @ w
        assert np.all(rows[1:] <= 1e-5)  # friction, CoP in the sole, yaw torque [N], [N·m]
        f_max = foot.weight * wbc.weight * (1 + cfg.ramp_margin)
        assert min(cfg.min_normal_force * foot.weight, f_max) - 1e-5 <= w[2] <= f_max + 1e-5
        # CoP of this foot inside its sole
        cop_local = np.array([-w[4], w[3]]) / w[2]
        assert np.all(np.abs(cop_local) <= np.array(wbc.half_extents) + 1e-7)
        # sole acceleration = −K_d · sole velocity
        acc = frame.jacobian @ sol.joint_accelerations + frame.drift
        np.testing.assert_allclose(acc, -cfg.contact_kd * frame.velocity, atol=1e-6)


def check_kkt(qp: DenseQp, x: np.ndarray) -> None:
    """Stationarity, primal feasibility and complementarity of ProxSuite's primal-dual result."""
    y, z = qp.equality_multipliers, qp.inequality_multipliers
    stationarity = qp.H @ x + qp.g + qp.A.T @ y + qp.C.T @ z
    assert np.max(np.abs(stationarity)) < 1e-5
    assert np.max(np.abs(qp.A @ x - qp.b)) < 1e-6
    Cx = qp.C @ x
    assert np.all(Cx <= qp.u + 1e-6) and np.all(Cx >= qp.l - 1e-6)
    assert np.all((qp.u - Cx)[z > 1e-6] < 1e-5)  # z > 0: upper bound active
    assert np.all((Cx - qp.l)[z < -1e-6] < 1e-5)  # z < 0: lower bound active


def double_support(wbc) -> ContactTargets:
    feet = sole_positions(wbc)
    return ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"]))


# ---- the contact cone ----------------------------------------------------------------------


def corner_wrench(forces: np.ndarray, hx: float, hy: float) -> np.ndarray:
    corners = np.array([[hx, hy, 0], [hx, -hy, 0], [-hx, hy, 0], [-hx, -hy, 0]])
    f = forces.sum(axis=0)
    tau = np.cross(corners, forces).sum(axis=0)
    return np.concatenate([f, tau])


def test_cone_contains_every_corner_force_resultant():
    """Corner forces inside pyramids |f_x|, |f_y| ≤ μ/√2 f_z give wrenches inside the cone."""
    mu, hx, hy = 0.7, 0.12, 0.07
    K = contact_cone(mu, hx, hy)
    rng = np.random.default_rng(0)
    for _ in range(2000):
        fz = rng.uniform(0, 100, size=4)
        ft = rng.uniform(-1, 1, size=(4, 2)) * (mu / np.sqrt(2) * fz)[:, None]
        w = corner_wrench(np.column_stack([ft, fz]), hx, hy)
        assert np.all(K[1:] @ w <= 1e-9 * (1 + np.abs(w).max()))


def test_cone_is_exact_every_cone_wrench_has_corner_forces():
    """Conversely each wrench in the cone (sampled near its faces) is a corner-force resultant."""
    mu, hx, hy = 0.7, 0.12, 0.07
    K = contact_cone(mu, hx, hy)
    m = mu / np.sqrt(2)
    corners = np.array([[hx, hy], [hx, -hy], [-hx, hy], [-hx, -hy]])
    # wrench = G · [f_x, f_y, f_z per corner]; corner pyramid rows P f_i ≤ 0
    G = np.zeros((6, 12))
    P = np.zeros((16, 12))
    for i, (x, y) in enumerate(corners):
        G[:3, 3 * i : 3 * i + 3] = np.eye(3)
        G[3:, 3 * i : 3 * i + 3] = np.array([[0, 0, y], [0, 0, -x], [-y, x, 0]])
        P[4 * i : 4 * i + 4, 3 * i : 3 * i + 3] = [[1, 0, -m], [-1, 0, -m], [0, 1, -m], [0, -1, -m]]
    rng = np.random.default_rng(1)
    accepted = 0
    while accepted < 200:
        w = np.concatenate([rng.uniform(-60, 60, 2), [100.0], rng.uniform(-9, 9, 2)])
        w = np.concatenate([w, rng.uniform(-12, 12, 1)])
        if np.any(K[1:] @ w > 0):
            continue
        accepted += 1
        res = linprog(np.zeros(12), A_ub=P, b_ub=np.zeros(16), A_eq=G, b_eq=w, bounds=(None, None))
        assert res.status == 0, f"wrench {w} in the cone has no corner forces"


# ---- model terms ---------------------------------------------------------------------------


def test_terms_drifts_match_pinocchio_accelerations(robot):
    """J q̈ + drift equals Pinocchio's CoM and sole accelerations for any q̈ (drift at q̈ = 0)."""
    wbc = make_wbc(robot)
    q, v = perturbed_state(robot, 3)
    wbc.update(q, v)
    t = wbc.terms
    a = np.random.default_rng(4).standard_normal(robot.nv)
    model, data = robot.pin_model, robot.pin_model.createData()
    pin.centerOfMass(model, data, q, v, a)
    acom = (t.centroidal_map[:3] @ a + t.centroidal_drift[:3]) / t.mass
    np.testing.assert_allclose(acom, data.acom[0], atol=1e-10)
    pin.forwardKinematics(model, data, q, v, a)
    for side in ("left", "right"):
        fid = robot.sole_frame_ids[side]
        ref = pin.getFrameAcceleration(model, data, fid, pin.ReferenceFrame.LOCAL).vector
        frame = t.frames[side]
        np.testing.assert_allclose(frame.jacobian @ a + frame.drift, ref, atol=1e-10)


def test_terms_sole_jacobian_matches_finite_differences(robot):
    """Sole velocity R·J_lin v equals the finite difference of the sole position along v."""
    wbc = make_wbc(robot)
    q, v = perturbed_state(robot, 5)
    wbc.update(q, v)
    eps = 1e-7
    for side in ("left", "right"):
        frame = wbc.terms.frames[side]
        J_lin, vel, _ = frame.world_linear()
        p0 = frame.position.copy()
        wbc.update(pin.integrate(robot.pin_model, q, eps * v), v)
        fd = (wbc.terms.frames[side].position - p0) / eps
        wbc.update(q, v)
        np.testing.assert_allclose(vel, fd, atol=1e-5)
        np.testing.assert_allclose(J_lin @ v, vel, atol=1e-12)


# ---- the QP --------------------------------------------------------------------------------


@pytest.mark.parametrize("state", ["stand", "perturbed"])
def test_qp_satisfies_dynamics_contacts_and_limits(robot, state):
    wbc = make_wbc(robot)
    q, v = (robot.stand_q, np.zeros(robot.nv)) if state == "stand" else perturbed_state(robot, 7)
    wbc.update(q, v)
    contacts = double_support(wbc)
    cop = wbc.terms.com[:2] + np.array([0.02, -0.03])  # [m]
    sol = wbc.compute(cop, COM_HEIGHT, OMEGA, contacts)
    check_solution(wbc, sol, contacts)
    x = np.concatenate([sol.joint_accelerations, sol.wrenches.ravel() / WRENCH_SCALE])
    check_kkt(wbc.qp, x)


def test_qp_realises_the_commanded_cop_at_rest(robot):
    """At rest the QP's net contact wrench has its CoP at the commanded CoP (the LIPM's p)."""
    wbc = make_wbc(robot)
    wbc.update(robot.stand_q, np.zeros(robot.nv))
    contacts = double_support(wbc)
    t = wbc.terms
    for offset in ([0.0, 0.0], [0.03, 0.05], [-0.04, -0.08]):
        cop = t.com[:2] + np.array(offset)
        sol = wbc.compute(cop, COM_HEIGHT + 0.0, OMEGA, contacts)
        net_f, net_moment = np.zeros(3), np.zeros(3)  # world frame, about the origin
        for k, side in enumerate(("left", "right")):
            frame = t.frames[side]
            f = frame.rotation @ sol.wrenches[k, :3]
            net_f += f
            net_moment += frame.rotation @ sol.wrenches[k, 3:] + np.cross(frame.position, f)
        realised = np.array([-net_moment[1], net_moment[0]]) / net_f[2]  # on z = 0
        np.testing.assert_allclose(realised, cop, atol=1e-3)
        com_acc = (t.centroidal_map[:3] @ sol.joint_accelerations + t.centroidal_drift[:3]) / t.mass
        # the CoM task, to the same 1 mm once divided by ω² (c̈ = ω²(c − p))
        np.testing.assert_allclose(com_acc[:2], OMEGA**2 * (t.com[:2] - cop), atol=OMEGA**2 * 1e-3)


def test_single_support_and_force_ramp(robot):
    wbc = make_wbc(robot)
    q, v = perturbed_state(robot, 11)
    wbc.update(q, v)
    feet = sole_positions(wbc)
    left = wbc.terms.frames["left"]
    cop = left.position[:2].copy()
    # force transfer: the right foot may carry at most 30 % of the weight (plus the margin)
    ramp = ContactTargets(standing_foot(feet["left"]), standing_foot(feet["right"], weight=0.3))
    sol = wbc.compute(cop, COM_HEIGHT, OMEGA, ramp)
    check_solution(wbc, sol, ramp)
    assert sol.wrenches[1, 2] <= 0.3 * wbc.weight * (1 + wbc.config.ramp_margin) + 1e-5
    # single support from rest: the right foot's wrench is exactly zero, its swing task is met
    wbc.update(robot.stand_q, np.zeros(robot.nv))
    feet = sole_positions(wbc)
    cop = wbc.terms.frames["left"].position[:2].copy()
    lift = feet["right"] + np.array([0.0, 0.0, 0.004])  # kp·4 mm = 26 m/s²
    swing = FootTarget(lift, np.zeros(3), np.zeros(3), 0.0, 0.0, 0.0, False, 0.0)
    single = ContactTargets(standing_foot(feet["left"]), swing)
    sol = wbc.compute(cop, COM_HEIGHT, OMEGA, single)
    check_solution(wbc, sol, single)
    right = wbc.terms.frames["right"]
    J, vel, drift = right.world_linear()
    acc = J @ sol.joint_accelerations + drift
    cfg = wbc.config
    target = cfg.swing_kp * (lift - right.position) - cfg.swing_kd * vel
    assert np.linalg.norm(acc - target) <= 0.02 * np.linalg.norm(target)  # met to 2 %


def test_joint_limits_bound_the_accelerations(robot):
    """A hip rolling toward its limit at 1 rad/s is decelerated so that q + v h + ½ q̈ h² stays
    inside the range over the horizon h; every other joint keeps its bound too."""
    wbc = make_wbc(robot)
    j = robot.joint_names.index("left_hip_roll")
    q, v = robot.stand_q.copy(), np.zeros(robot.nv)
    q[7 + j] = robot.joint_upper[j] - 0.01  # [rad]
    v[6 + j] = 1.0  # [rad/s]
    wbc.update(q, v)
    contacts = double_support(wbc)
    sol = wbc.compute(wbc.terms.com[:2], COM_HEIGHT, OMEGA, contacts)
    check_solution(wbc, sol, contacts)
    h = wbc.config.joint_limit_horizon
    reach = q[7:] + v[6:] * h + 0.5 * sol.joint_accelerations[6:] * h**2
    assert np.all(reach <= robot.joint_upper + 1e-6) and np.all(reach >= robot.joint_lower - 1e-6)
    assert sol.joint_accelerations[6 + j] <= 2 * (0.01 - 1.0 * h) / h**2 + 1e-6  # ≤ −18 rad/s²


def test_warm_start_matches_cold_solves(robot):
    """The warm-started solver gives the cold solver's solution on a sequence of states."""
    warm = make_wbc(robot)
    cold = make_wbc(robot, WbcConfig(qp=ProxQpSettings(warm_start=False)))
    rng = np.random.default_rng(12)
    q, v = robot.stand_q.copy(), np.zeros(robot.nv)
    for _ in range(30):
        v[6:] = 0.9 * v[6:] + 0.05 * rng.standard_normal(robot.nv - 6)
        q = pin.integrate(robot.pin_model, q, 0.005 * v)
        for wbc in (warm, cold):
            wbc.update(q, v)
        contacts = double_support(warm)
        cop = warm.terms.com[:2] + rng.uniform(-0.03, 0.03, 2)
        a = warm.compute(cop, COM_HEIGHT, OMEGA, contacts)
        b = cold.compute(cop, COM_HEIGHT, OMEGA, contacts)
        np.testing.assert_allclose(a.joint_torques, b.joint_torques, atol=1e-3)  # [N·m]
        np.testing.assert_allclose(a.wrenches, b.wrenches, atol=1e-3)  # [N]


def test_infeasible_qp_raises_with_status_in_bounded_time():
    """x ≥ 1 and x ≤ −1: SolverError keeping the status and the problem, never an answer."""
    qp = DenseQp(2, 0, 2)
    qp.H[:] = np.eye(2)
    qp.C[:] = [[1.0, 0.0], [1.0, 0.0]]
    qp.l[:] = [1.0, -NO_BOUND]
    qp.u[:] = [NO_BOUND, -1.0]
    start = time.perf_counter()
    with pytest.raises(SolverError) as err:
        qp.solve()
    assert time.perf_counter() - start < 0.5  # [s] the iteration caps hold
    assert err.value.status in {"PROXQP_PRIMAL_INFEASIBLE", "PROXQP_MAX_ITER_REACHED"}
    np.testing.assert_array_equal(err.value.problem.u, [NO_BOUND, -1.0])
    assert (qp.solves, qp.retries, qp.failures) == (1, 1, 1)  # the cold retry failed too


def test_a_failed_solve_leaves_no_state_behind(robot):
    """After an infeasible tick (one joint's acceleration bounded below by +1 and above by −1
    rad/s²) the next feasible tick gives a fresh solver's answer: nothing of the failed solve
    carries over to the ticks that follow."""
    wbc, fresh = make_wbc(robot), make_wbc(robot)
    q, v = perturbed_state(robot, 5)
    for w in (wbc, fresh):
        w.update(q, v)
    contacts = double_support(wbc)
    cop = wbc.terms.com[:2].copy()
    wbc.compute(cop, COM_HEIGHT, OMEGA, contacts)
    wbc.build(cop, COM_HEIGHT, OMEGA, contacts)
    row = wbc.qp.C.shape[0] - 1  # the last joint's position-limit row (bounds q̈ of that joint)
    wbc.qp.l[row], wbc.qp.u[row] = 1.0, -1.0
    with pytest.raises(SolverError):
        wbc.solve()
    assert wbc.qp.retries == 1 and wbc.qp.failures == 1
    a = wbc.compute(cop, COM_HEIGHT, OMEGA, contacts)
    b = fresh.compute(cop, COM_HEIGHT, OMEGA, contacts)
    np.testing.assert_allclose(a.joint_torques, b.joint_torques, atol=1e-4)  # [N·m]
    np.testing.assert_allclose(a.wrenches, b.wrenches, atol=1e-4)  # [N]
    check_solution(wbc, a, contacts)


def test_no_bound_value_behaves_like_an_omitted_bound():
    """One-sided rows with l = −NO_BOUND solve exactly like ProxSuite's own l = None."""
    rng = np.random.default_rng(2)
    n, n_in = 6, 8
    M = rng.standard_normal((n, n))
    H, g = M @ M.T + np.eye(n), rng.standard_normal(n)
    C, u = rng.standard_normal((n_in, n)), rng.uniform(-0.5, 0.5, n_in)
    ref = proxsuite.proxqp.dense.QP(n, 0, n_in)
    ref.settings.eps_abs = 1e-10
    ref.init(H, g, None, None, C, None, u)
    ref.solve()
    qp = DenseQp(n, 0, n_in, ProxQpSettings(eps_abs=1e-10))
    qp.H[:], qp.g[:], qp.C[:], qp.u[:] = H, g, C, u
    assert np.all(qp.l == -NO_BOUND)
    x = qp.solve()
    np.testing.assert_allclose(x, ref.results.x, atol=1e-8)
    assert np.any(C @ x > u - 1e-8)  # some constraint is active: the bounds matter


def test_each_support_has_its_own_qp_without_the_swing_wrench(robot):
    """A swinging sole has no wrench variables, equality or cone rows: the single-support QP is
    6 variables, 6 equalities and 17 rows smaller, built once and reused, and its solution (the
    swing wrench exactly zero) satisfies every constraint of the double-support layout too."""
    wbc = make_wbc(robot)
    wbc.update(robot.stand_q, np.zeros(robot.nv))
    feet = sole_positions(wbc)
    both = double_support(wbc)
    wbc.compute(feet["left"][:2], COM_HEIGHT, OMEGA, both)
    double = wbc.qp
    n, n_eq, n_in = double.H.shape[0], double.A.shape[0], double.C.shape[0]
    assert (n, n_eq, n_in) == (robot.nv + 12, 18, 2 * CONE_ROWS + (robot.nv - 6))
    swing = FootTarget(feet["right"], np.zeros(3), np.zeros(3), 0.0, 0.0, 0.0, False, 0.0)
    single = ContactTargets(standing_foot(feet["left"]), swing)
    sol = wbc.compute(feet["left"][:2], COM_HEIGHT, OMEGA, single)
    assert (wbc.qp.H.shape[0], wbc.qp.A.shape[0], wbc.qp.C.shape[0]) == (
        n - 6,
        n_eq - 6,
        n_in - CONE_ROWS,
    )
    assert np.all(sol.wrenches[1] == 0.0)
    check_solution(wbc, sol, single)
    check_kkt(wbc.qp, np.concatenate([sol.joint_accelerations, sol.wrenches[0] / WRENCH_SCALE]))
    wbc.compute(feet["left"][:2], COM_HEIGHT, OMEGA, both)
    assert wbc.qp is double  # built once per support, then refilled in place


def test_an_active_torque_limit_solves_the_qp_with_the_torque_rows(robot):
    """The tick's QP leaves the torque rows out and checks its torques against them. Within the
    limits its solution is the whole QP's (KKT of the QP without them, and the torque rows
    satisfied: a relaxation's optimum that is feasible). With the hip-pitch limits set below
    what a perturbed state asks of them, the check fails and the whole QP is solved: its KKT
    conditions hold with the torque rows in it, every constraint holds on the model terms, and
    the limits are active."""
    q, v = perturbed_state(robot, 11)
    free = make_wbc(robot)
    free.update(q, v)
    contacts = double_support(free)
    cop = 0.5 * (sole_positions(free)["left"][:2] + sole_positions(free)["right"][:2])
    sol = free.compute(cop, COM_HEIGHT, OMEGA, contacts)
    assert free._support.full_solves == 0 and free._support.full is None
    check_solution(free, sol, contacts)
    tau = sol.joint_torques
    hips = np.array(["hip" in name and "pitch" in name for name in robot.joint_names])
    assert hips.sum() == 2 and np.all(np.abs(tau[hips]) > 1.0)  # [N·m] what they carry
    limits = robot.torque_limits.copy()
    limits[hips] = 0.5 * np.abs(tau[hips])
    tight = make_wbc(robot, torque_limits=limits)
    tight.update(q, v)
    sol = tight.compute(cop, COM_HEIGHT, OMEGA, contacts)
    sqp = tight._support
    assert sqp.full_solves == 1
    x = np.concatenate([sol.joint_accelerations, sol.wrenches.ravel() / WRENCH_SCALE])
    check_kkt(sqp.full, x)
    check_solution(tight, sol, contacts)
    assert np.all(np.abs(np.abs(sol.joint_torques[hips]) - limits[hips]) < 1e-5)
    # the solution is not the one without the limits: they cost the tasks something
    assert np.max(np.abs(sol.joint_torques - tau)) > 1.0


def test_recovering_lets_the_angular_momentum_take_what_the_sole_cannot(robot):
    """At rest in double support, a CoP commanded 6 cm beyond the outer edge of the left sole (a
    push beyond W): the QP keeps its CoP inside the sole either way. Recovering (beyond W), the
    horizontal L̇ is priced low and the CoM's acceleration follows the LIPM's c̈ = ω²(c − p): the
    centroidal moment pivot c − c̈/ω² goes where the sole cannot, carried by L̇ (the hip
    strategy); otherwise L̇ costs more than the CoM's error and the CoM falls short of the LIPM."""
    wbc = make_wbc(robot)
    wbc.update(robot.stand_q, np.zeros(robot.nv))
    contacts = double_support(wbc)
    t = wbc.terms
    edge = sole_positions(wbc)["left"][1] + wbc.half_extents[1]  # [m] outer edge of the left sole
    cop = np.array([t.com[0], edge + 0.06])
    pivots, momenta = {}, {}
    for recovering in (False, True):
        wbc.recovering = recovering
        sol = wbc.compute(cop, COM_HEIGHT, OMEGA, contacts)
        x = np.concatenate([sol.joint_accelerations, sol.wrenches.ravel() / WRENCH_SCALE])
        check_kkt(wbc.qp, x)
        for w in sol.wrenches:  # each sole's CoP in the sole (to the solver's tolerance)
            cop_local = np.array([-w[4], w[3]]) / w[2]
            assert np.all(np.abs(cop_local) <= np.array(wbc.half_extents) + 1e-6)
        rates = t.centroidal_map @ sol.joint_accelerations + t.centroidal_drift
        com_acc = rates[:3] / t.mass
        pivots[recovering] = t.com[1] - com_acc[1] / OMEGA**2  # [m]
        momenta[recovering] = abs(rates[3])  # |L̇_x| [N·m]
    # measured: the pivot makes 45 % of the 6 cm normally, 96 % recovering
    assert pivots[False] < cop[1] - 0.02 and abs(pivots[True] - cop[1]) < 0.005
    assert momenta[True] > 3.0 * momenta[False]
    # the pivot's offset from the CoP at the sole's edge is L̇'s: m g (pivot − edge) ≈ |L̇_x|
    assert momenta[True] == pytest.approx(t.mass * GRAVITY * (pivots[True] - edge), rel=0.1)
