"""Dead-beat gain, mRPI sets and control margins: Table I, invariance (16), minimality, Raković."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import root

from humanoid_rmpc.theory.invariant import (
    closed_loop_matrix,
    control_margin,
    control_margin_width,
    deadbeat_gain,
    deadbeat_k,
    deadbeat_mrpi,
    deadbeat_tube_generators,
    gain_sweep,
    is_stabilising,
    rakovic_outer_mrpi,
)
from humanoid_rmpc.theory.lipm import lipm_matrices
from humanoid_rmpc.theory.sets import Polytope

OMEGA, TAU = 3.5, 0.005  # Table I [1/s], [s]
W_TABLE = Polytope.interval(-0.05, 0.05)  # Table I [m]
W_SKEW = Polytope.interval(-0.02, 0.05)  # a non-symmetric uncertainty set [m]
A, B = lipm_matrices(OMEGA, TAU)
K_DB = deadbeat_gain(OMEGA, TAU)
# Two stabilising non-dead-beat gains: complex closed-loop eigenvalues, and a negative real one.
OTHER_GAINS = [60.0 * np.array([1.0, 0.05]), 150.0 * np.array([1.0, 0.15])]


def one_step_image(K: np.ndarray, Z: Polytope, W: Polytope) -> Polytope:
    """(A + BK) Z ⊕ B W, the right-hand side of (16)."""
    return Z.linear_map(closed_loop_matrix(A, B, K)).minkowski_sum(W.linear_map(B[:, None]))


def mrpi_support(K: np.ndarray, W: Polytope, dirs: np.ndarray, terms: int = 20_000) -> np.ndarray:
    """h_{Z∞}(d) = Σ_i h_W((A_K^i B)·d) by direct summation (tail < 1e-30 for these gains)."""
    A_K = closed_loop_matrix(A, B, K)
    lo, hi = W.bounds()
    x, total = B.copy(), np.zeros(len(dirs))
    for _ in range(terms):
        proj = dirs @ x
        total += np.maximum(proj * lo, proj * hi)
        x = A_K @ x
    return total


def test_table_one_gain_and_control_margin():
    assert deadbeat_k(OMEGA, TAU) == pytest.approx(57.6, abs=0.05)
    # KB = k(1 − cosh ωτ − sinh ωτ) = −e^{ωτ}. The paper's eq. (25) prints −e^{−ωτ}; the
    # mathematics (and Table I's KZ = ±0.051 m, since e^{−ωτ}·0.05 = 0.049) give −e^{ωτ}.
    assert K_DB @ B == pytest.approx(-np.exp(OMEGA * TAU), rel=1e-12)
    Z = deadbeat_mrpi(OMEGA, TAU, W_TABLE)
    lo, hi = control_margin(K_DB, Z).bounds()
    assert lo == pytest.approx(-0.051, abs=5e-4) and hi == pytest.approx(0.051, abs=5e-4)
    assert hi == pytest.approx(np.exp(OMEGA * TAU) * 0.05, rel=1e-12)  # KZ = KBW
    assert control_margin_width(OMEGA, TAU, K_DB, 0.05) == pytest.approx(hi, rel=1e-12)


def test_deadbeat_gain_resets_the_capture_point_error():
    A_K = closed_loop_matrix(A, B, K_DB)
    np.testing.assert_allclose(K_DB @ A_K, 0.0, atol=1e-12)  # (21)
    np.testing.assert_allclose(np.array([1.0, 1.0 / OMEGA]) @ A_K, 0.0, atol=1e-14)  # (24)
    assert is_stabilising(A, B, K_DB)
    np.testing.assert_allclose(
        sorted(np.abs(np.linalg.eigvals(A_K))), [0, np.exp(-OMEGA * TAU)], atol=1e-12
    )


def test_closed_loop_powers_of_b_are_geometric():
    A_K = closed_loop_matrix(A, B, K_DB)
    first = A_K @ B
    power = first.copy()
    for i in range(1, 300):
        np.testing.assert_allclose(power, np.exp(-OMEGA * TAU * (i - 1)) * first, rtol=1e-9)
        power = A_K @ power
    G = deadbeat_tube_generators(OMEGA, TAU)
    np.testing.assert_allclose(G[:, 0], B, rtol=1e-15)
    tail, power = np.zeros(2), first.copy()
    for _ in range(6000):  # Σ_{i≥1} (A+BK)^i B by brute force (e^{-ωτ·6000} ≈ 1e-46)
        tail += power
        power = A_K @ power
    np.testing.assert_allclose(G[:, 1], tail, rtol=1e-10)


def test_appendix_root_is_lambda_equal_inverse_omega():
    def residual(p):
        K = p[0] * np.array([1.0, p[1]])
        return K @ closed_loop_matrix(A, B, K) / p[0]

    sol = root(residual, x0=[40.0, 0.2], tol=1e-14)
    # a root to round-off (MINPACK may report "xtol too small" there: no further progress)
    assert np.abs(residual(sol.x)).max() < 1e-13
    k, lam = sol.x
    assert lam == pytest.approx(1.0 / OMEGA, rel=1e-9) and lam**2 * OMEGA**2 == pytest.approx(1.0)
    assert k == pytest.approx(deadbeat_k(OMEGA, TAU), rel=1e-9)
    # The negative root λ = −ω⁻¹ also solves K(A + BK) = 0, with KB = −e^{−ωτ} (the value (25)
    # prints) but an unstable closed loop (eigenvalue e^{ωτ}): the paper's choice is right.
    e_minus = np.exp(-OMEGA * TAU)
    K_neg = e_minus / (e_minus - 1.0) * np.array([1.0, -1.0 / OMEGA])
    np.testing.assert_allclose(K_neg @ closed_loop_matrix(A, B, K_neg), 0.0, atol=1e-12)
    assert K_neg @ B == pytest.approx(-e_minus, rel=1e-12)
    assert not is_stabilising(A, B, K_neg)


@pytest.mark.parametrize("W", [W_TABLE, W_SKEW], ids=["symmetric", "skewed"])
def test_exact_deadbeat_tube_is_invariant(W):
    Z = deadbeat_mrpi(OMEGA, TAU, W)
    image = one_step_image(K_DB, Z, W)
    assert Z.contains_set(image, tol=1e-9) and image.contains_set(Z, tol=1e-9)  # (16)
    # (17) along sampled trajectories: δ ∈ Z, v ∈ W ⇒ δ⁺ ∈ Z.
    rng = np.random.default_rng(0)
    verts = Z.vertices()
    deltas = rng.dirichlet(np.ones(len(verts)), 500) @ verts
    lo, hi = W.bounds()
    v = rng.uniform(lo, hi, 500)
    nxt = deltas @ closed_loop_matrix(A, B, K_DB).T + v[:, None] * B
    assert Z.contains(nxt, tol=1e-12).all()


@pytest.mark.parametrize("W", [W_TABLE, W_SKEW], ids=["symmetric", "skewed"])
def test_exact_deadbeat_tube_is_the_limit_of_the_partial_sums(W):
    Z = deadbeat_mrpi(OMEGA, TAU, W)
    angles = np.linspace(0.0, 2.0 * np.pi, 97)
    dirs = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    np.testing.assert_allclose(Z.support(dirs), mrpi_support(K_DB, W, dirs), atol=1e-14)


@pytest.mark.parametrize("W", [W_TABLE, W_SKEW], ids=["symmetric", "skewed"])
def test_rakovic_approximation_brackets_the_exact_deadbeat_tube(W):
    eps = 1e-6
    res = rakovic_outer_mrpi(A, B, K_DB, W, eps)
    Z = deadbeat_mrpi(OMEGA, TAU, W)
    assert 0.0 < res.alpha < 1.0 and res.eps <= eps
    assert res.Z.contains_set(Z, tol=1e-12)  # outer approximation of the mRPI set
    box = Polytope.box([-res.eps, -res.eps], [res.eps, res.eps])
    assert Z.minkowski_sum(box).contains_set(res.Z, tol=1e-12)  # Z(α,s) ⊆ Z∞ ⊕ B∞(ε)
    c = res.center
    scaled = Z.translate(-c).scale(res.outer_scale).translate(c)
    assert scaled.contains_set(res.Z, tol=1e-12)  # Z(α,s) − c ⊆ (1+α)/(1−α) (Z∞ − c)
    assert not Z.contains_set(res.Z, tol=1e-12)  # strictly larger: an outer approximation
    assert res.Z.contains_set(one_step_image(K_DB, res.Z, W), tol=1e-12)  # RPI


@pytest.mark.parametrize("K", OTHER_GAINS, ids=["complex-poles", "negative-pole"])
def test_rakovic_approximation_for_other_gains_is_rpi_and_eps_close(K):
    eps = 1e-6
    assert is_stabilising(A, B, K)
    res = rakovic_outer_mrpi(A, B, K, W_SKEW, eps)
    assert res.Z.contains_set(one_step_image(K, res.Z, W_SKEW), tol=1e-12)  # RPI
    assert res.Z.contains_set(res.F_s, tol=1e-12)
    angles = np.linspace(0.0, 2.0 * np.pi, 181)
    dirs = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    exact = mrpi_support(K, W_SKEW, dirs)
    approx = res.Z.support(dirs)
    assert np.all(approx >= exact - 1e-12)  # Z∞ ⊆ Z(α, s)
    assert np.all(approx <= exact + res.eps * np.abs(dirs).sum(axis=1) + 1e-12)  # ⊆ Z∞ ⊕ B∞(ε)
    width = control_margin_width(OMEGA, TAU, K, 0.035)
    lo, hi = control_margin(K, res.Z).bounds()
    assert width <= 0.5 * (hi - lo) <= width + res.eps * np.abs(K).sum() + 1e-12
    assert width > np.exp(OMEGA * TAU) * 0.035  # wider than the dead-beat margin


def test_plain_scaled_partial_sum_is_not_invariant_for_an_interval_disturbance():
    # Why the criterion is applied to F_2 = BW ⊕ A_K BW: with the segment BW no α < 1 gives
    # A_K^s BW ⊆ α BW, and (1 − α)⁻¹ F_s is then not RPI — the extra term α A_K F_s is needed.
    K = OTHER_GAINS[0]
    res = rakovic_outer_mrpi(A, B, K, W_TABLE, 1e-6)
    plain = res.F_s.scale(1.0 / (1.0 - res.alpha))
    assert not plain.contains_set(one_step_image(K, plain, W_TABLE), tol=1e-12)


def test_rakovic_rejects_unstable_gains_and_unreachable_eps():
    with pytest.raises(ValueError, match="not stabilising"):
        rakovic_outer_mrpi(A, B, np.array([1.0, 0.0]), W_TABLE, 1e-6)
    with pytest.raises(ValueError, match="no s ≤ 50 meets"):
        rakovic_outer_mrpi(A, B, K_DB, W_TABLE, 1e-6, max_s=50)
    with pytest.raises(ValueError, match="not stabilising"):
        control_margin_width(OMEGA, TAU, np.array([1.0, 0.0]), 0.05)


def test_gain_sweep_minimum_is_the_deadbeat_gain():
    k_db = deadbeat_k(OMEGA, TAU)
    ks = np.concatenate([np.linspace(2.0, 160.0, 41), [k_db]])
    lams = np.concatenate([np.linspace(0.02, 0.6, 30), [1.0 / OMEGA]])
    sweep = gain_sweep(OMEGA, TAU, 0.05, np.sort(ks), np.sort(lams))
    assert sweep.k_min == pytest.approx(k_db, rel=1e-12)
    assert sweep.lambda_min == pytest.approx(1.0 / OMEGA, rel=1e-12)
    assert sweep.kz_min == pytest.approx(np.exp(OMEGA * TAU) * 0.05, rel=1e-10)
    finite = np.isfinite(sweep.kz_half_width)
    assert finite.sum() > 200 and np.all(sweep.converged == finite)
    others = finite.copy()
    others[
        np.argmin(np.abs(sweep.k_values - k_db)), np.argmin(np.abs(sweep.lambda_values - 1 / OMEGA))
    ] = False
    assert np.all(sweep.kz_half_width[others] > sweep.kz_min + 1e-6)
    for i, j in [(0, 0), (10, 5), (30, 20), (40, 29)]:  # NaN exactly where A + BK is unstable
        K = sweep.k_values[i] * np.array([1.0, sweep.lambda_values[j]])
        assert finite[i, j] == is_stabilising(A, B, K)


@pytest.mark.parametrize(
    "ks, lams",
    [
        (np.linspace(5.0, 120.0, 47), np.linspace(0.1, 0.5, 41)),  # global, coarse
        (np.arange(45.0, 70.0, 0.3), np.arange(0.24, 0.33, 0.001)),  # around (22), fine
    ],
    ids=["coarse", "fine"],
)
def test_gain_sweep_minimiser_is_within_grid_resolution_of_deadbeat(ks, lams):
    sweep = gain_sweep(OMEGA, TAU, 0.05, ks, lams)
    # KZ has a kink minimum at (22) in an oblique valley of the (k, λ) plane, so the best grid
    # node may be the second-nearest one along an axis: two cells is the grid's resolution.
    assert abs(sweep.k_min - deadbeat_k(OMEGA, TAU)) <= 2.0 * (ks[1] - ks[0])
    assert abs(sweep.lambda_min - 1.0 / OMEGA) <= 2.0 * (lams[1] - lams[0])
    assert sweep.kz_min > np.exp(OMEGA * TAU) * 0.05  # no grid gain beats dead-beat
