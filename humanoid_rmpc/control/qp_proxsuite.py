"""A dense ProxSuite QP of fixed size, built once and re-solved every control tick.

    min_x ½ xᵀ H x + gᵀ x   s.t.   A x = b,   l ≤ C x ≤ u

The caller fills the preallocated arrays :attr:`H`, :attr:`g`, :attr:`A`, :attr:`b`, :attr:`C`,
:attr:`l`, :attr:`u` in place and calls :meth:`solve`. The first solve initialises the solver and
computes its Ruiz preconditioner; later solves ``update()`` the data and keep that preconditioner
(recomputing it costs ~190 µs on a whole-body QP), warm-starting from the previous primal-dual
result, or from a primal point the caller gives (a QP of another shape solved last tick). Every
solve checks ``results.info.status``; anything but ``PROXQP_SOLVED`` raises
:class:`~humanoid_rmpc.errors.SolverError` with the status and a copy of the problem.

The rows of A and C are one array (A on top), and b above l and u (:attr:`rows`,
:attr:`lower`, :attr:`upper`): a backend that takes equalities as rows with equal bounds reads
them without a copy.

Proximal step ρ. ProxSuite's default ρ = 1e-6 regularises H + ρI for QPs that are only
convex; the whole-body QP is strictly convex (its regularisation makes H ≥ 1e-4 I), and with
ρ = 1e-8 the recorded whole-body QPs of `walk_forward` took 2.58 iterations on average instead
of 4.16, their torques within 5e-5 N·m of an exact active-set solution instead of 4.5e-4
(``benchmarks/bench_wbc_qp.py``).

Absent bounds: a one-sided row gets ``±NO_BOUND``, the value ProxSuite itself stores for a bound
given as ``None`` (``helpers::infinite_bound = sqrt(DBL_MAX)``), so it is treated exactly like an
omitted bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import proxsuite

from humanoid_rmpc.aligned import aligned_full, aligned_zeros
from humanoid_rmpc.errors import SolverError

NO_BOUND = float(np.sqrt(np.finfo(float).max))  # ProxSuite's own "infinite" bound value
_SOLVED = proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED


@dataclass(frozen=True)
class ProxQpSettings:
    """Solver settings. Tolerances are absolute, on the ∞-norm of the unscaled residuals."""

    eps_abs: float = 1e-7  # [N], [m/s²]: the dynamics residual bound
    eps_rel: float = 0.0
    eps_primal_inf: float = 1e-8  # the default 1e-4 declared feasible whole-body QPs infeasible
    eps_dual_inf: float = 1e-8
    rho: float = 1e-8  # proximal step; H ≥ 1e-4 I needs none (module docstring)
    max_iter: int = 15  # caps on the outer and the inner iterations per outer one: a failing
    max_iter_in: int = 15  # solve ran for seconds; normal ones take 2-20 in all
    warm_start: bool = True


@dataclass(frozen=True)
class QpProblem:
    """A copy of one problem's data, kept by a :class:`SolverError` for inspection."""

    H: np.ndarray
    g: np.ndarray
    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    l: np.ndarray
    u: np.ndarray


class DenseQp:
    """A ProxSuite dense QP with ``n`` variables, ``n_eq`` equalities, ``n_in`` inequalities."""

    def __init__(
        self, n: int, n_eq: int, n_in: int, settings: ProxQpSettings | None = None
    ) -> None:
        self.settings = settings or ProxQpSettings()
        self.H = aligned_zeros((n, n))
        self.g = aligned_zeros(n)
        self.rows = aligned_zeros((n_eq + n_in, n))  # [A; C]
        self.lower = aligned_full(n_eq + n_in, -NO_BOUND)  # [b; l]
        self.upper = aligned_full(n_eq + n_in, NO_BOUND)  # [b; u]
        self.lower[:n_eq] = self.upper[:n_eq] = 0.0
        self.A, self.C = self.rows[:n_eq], self.rows[n_eq:]
        self.b, self.l, self.u = self.lower[:n_eq], self.lower[n_eq:], self.upper[n_eq:]
        self.n_eq = n_eq
        self._sizes = (n, n_eq, n_in)
        self._qp = self._new_solver(self.settings.warm_start)
        self._initialised = False
        self.solves = 0
        self.retries = 0  # warm solves that failed and were redone from scratch
        self.failures = 0  # solves that raised

    def _new_solver(self, warm_start: bool) -> proxsuite.proxqp.dense.QP:
        """A ProxSuite object with this QP's sizes and settings (no state from earlier solves)."""
        qp = proxsuite.proxqp.dense.QP(*self._sizes)
        s = qp.settings
        s.eps_abs = self.settings.eps_abs
        s.eps_rel = self.settings.eps_rel
        s.eps_primal_inf = self.settings.eps_primal_inf
        s.eps_dual_inf = self.settings.eps_dual_inf
        s.default_rho = self.settings.rho
        s.max_iter = self.settings.max_iter
        s.max_iter_in = self.settings.max_iter_in
        s.verbose = False
        s.initial_guess = (
            proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            if warm_start
            else proxsuite.proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS
        )
        return qp

    def problem(self) -> QpProblem:
        """A copy of the current data."""
        return QpProblem(
            *(x.copy() for x in (self.H, self.g, self.A, self.b, self.C, self.l, self.u))
        )

    def solve(self, initial: np.ndarray | None = None) -> np.ndarray:
        """Solve the current data; return the primal solution x (a view, valid until next solve).

        ``initial``: a primal starting point (n,) instead of the previous result (whose problem
        may be far from this one).

        A warm-started solve that fails is retried once from scratch by a new solver object (new
        preconditioner, no initial guess; counted in :attr:`retries`), which then replaces the
        old one: on whole-body QPs the warm path occasionally declared a feasible problem
        infeasible after a long sequence.
        """
        qp = self._qp
        data = (self.H, self.g, self.A, self.b, self.C, self.l, self.u)
        if self._initialised:
            qp.update(*data, update_preconditioner=False)
        else:
            qp.init(*data, True)
            self._initialised = True
        if initial is not None and self.settings.warm_start:
            qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START
            qp.solve(initial, None, None)
            qp.settings.initial_guess = (
                proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            )
        else:
            qp.solve()
        self.solves += 1
        if qp.results.info.status != _SOLVED and self.settings.warm_start:
            # Re-initialising the same object kept the state of the failed solve (its proximal
            # step sizes), and the retry failed on QPs a new object solved in ~15 iterations.
            self.retries += 1
            qp = self._new_solver(warm_start=False)
            qp.init(*data, True)
            qp.solve()
            qp.settings.initial_guess = (
                proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            )
            self._qp = qp  # the next tick warm-starts from this object's result
        info = qp.results.info
        if info.status != _SOLVED:
            self.failures += 1
            raise SolverError(
                f"whole-body QP not solved after {info.iter} iterations "
                f"(primal residual {info.pri_res:.2e}, dual residual {info.dua_res:.2e})",
                status=info.status.name,
                problem=self.problem(),
            )
        return qp.results.x

    @property
    def solution(self) -> np.ndarray:
        """Primal solution x of the last solve."""
        return self._qp.results.x

    @property
    def iterations(self) -> int:
        return int(self._qp.results.info.iter)

    @property
    def equality_multipliers(self) -> np.ndarray:
        """y of the Lagrangian ½xᵀHx + gᵀx + yᵀ(Ax − b) + zᵀ(Cx − ·)."""
        return self._qp.results.y

    @property
    def inequality_multipliers(self) -> np.ndarray:
        """z: positive where an upper bound is active, negative where a lower bound is."""
        return self._qp.results.z
