"""Section VI of the paper on the LIPM plant: scenarios 1-3 and a Monte-Carlo of random W."""

from __future__ import annotations

import json

import numpy as np
import pytest

from humanoid_rmpc.app.controller import build_setup
from humanoid_rmpc.app.runner import run
from humanoid_rmpc.app.summary import exit_code, summarize
from humanoid_rmpc.scenario.schema import parse_scenario

COP_TOL = 1e-6  # [m] QP primal tolerance (see app.summary.COP_TOLERANCE)


def _run(scenario_data, name, scheme, edit=None, closed_form=True):
    data = scenario_data(name)
    data["mpc"]["scheme"] = scheme
    if edit is not None:
        edit(data)
    setup = build_setup(parse_scenario(data, name=name))
    result = run(setup, closed_form=closed_form)
    summary = summarize(result)
    json.dumps(summary, allow_nan=False)  # strict JSON: null, never NaN or Infinity
    return result, summary


def _boundary(setup) -> float:
    """Upper y bound of 𝒫 ⊖ KZ of the first phase (0.0191 m; the paper rounds it to 0.019)."""
    return setup.tightened[0].support(np.array([0.0, 1.0]))


@pytest.mark.parametrize("scheme", ["ol", "cl"])
def test_s1_ol_and_cl_stay_stuck_on_the_margin_boundary(scenario_data, scheme):
    result, summary = _run(scenario_data, "paper_s1_shift", scheme)
    boundary = _boundary(result.setup)
    cp = result.log["capture_point"][:, 1]
    assert summary["completed"] and exit_code(summary) == 0
    # Fig. 2: the CP cannot follow p_d = 0 and stays on the boundary of the control margin.
    assert np.all(np.abs(cp - boundary) < 1e-6)
    assert abs(result.log["desired_cop"][-1, 1]) < 1e-12


def test_s1_rcl_moves_the_capture_point_to_the_foot_centre(scenario_data):
    result, summary = _run(scenario_data, "paper_s1_shift", "rcl")
    t, cp = result.log["time"], result.log["capture_point"][:, 1]
    assert summary["completed"] and summary["cop_min_margin_m"] > 0
    assert np.all(np.abs(cp[t >= 3.0]) < 1e-3)  # Fig. 3
    assert summary["tube_max_gauge"] <= 1 + 1e-9


def test_s1_at_the_rounded_0p019_ol_escapes_slowly(scenario_data):
    """The paper's 0.019 m lies 0.12 mm inside the exact boundary 0.01912 m: that gap lets the
    CoP sit just beyond the CP, and the CP leaves exponentially (ξ̇ = ω(ξ − p)). Being stuck
    (Fig. 2) needs the desired position exactly on the boundary, as the scenario file states."""

    def rounded(data):
        data["plan"]["desired"][0] = {"start_s": 0.0, "cop_m": [0.0, 0.019]}

    result, _ = _run(scenario_data, "paper_s1_shift", "ol", rounded)
    cp = result.log["capture_point"][:, 1]
    t = result.log["time"]
    assert cp[t < 1.2].max() > 0.0189  # still near the start for a while
    assert abs(cp[-1]) < 1e-3  # then reaches the centre


def test_s2_cl_diverges_after_the_first_uncertainty(scenario_data):
    result, summary = _run(scenario_data, "paper_s2_uncertainty", "cl")
    assert summary["fell"] and exit_code(summary) == 1
    assert 1.0 < summary["fall_time_s"] < 3.0  # during the constant maximal uncertainty (Fig. 4)
    relaxed_times = result.log["mpc_time"][result.log["mpc_relaxed"].astype(bool)]
    assert relaxed_times.min() >= 1.0 and relaxed_times.min() <= 1.2  # (29) lost at once


@pytest.mark.parametrize("scheme", ["ol", "rcl"])
def test_s2_ol_and_rcl_keep_the_cop_in_P_and_the_error_in_Z(scenario_data, scheme):
    result, summary = _run(scenario_data, "paper_s2_uncertainty", scheme)
    assert summary["completed"] and not summary["fell"] and exit_code(summary) == 0
    assert summary["cop_min_margin_m"] >= -COP_TOL  # p ∈ 𝒫 at every τ
    assert summary["tube_max_gauge"] <= 1 + 1e-9  # δ ∈ Z at every τ
    assert summary["mpc_failures"] == 0
    # (32): ξ − ξ_ref ∈ [1 ω⁻¹] Z; with the dead-beat gain that is B-row·W = (1 − e^{ωτ}) W.
    setup, log = result.setup, result.log
    xi_ref = log["reference"][:, 1, 0] + log["reference"][:, 1, 1] / setup.omega
    bound = (np.exp(setup.omega * setup.scenario.timing.tau) - 1.0) * 0.05
    assert np.max(np.abs(log["capture_point"][:, 1] - xi_ref)) <= bound + 1e-9
    # The reference is kept stationary (Fig. 5): p_ref stays in the tightened foot.
    assert np.max(log["cop_reference"][:, 1]) <= _boundary(setup) + COP_TOL


@pytest.mark.parametrize("scheme", ["ol", "cl", "rcl"])
def test_s3_walk_outcomes(scenario_data, scheme):
    """Fig. 6 on this plan: every scheme completes the nine steps with the CoP in 𝒫 (the
    measured outcome; CL's divergence of the paper is not reproduced here, see README)."""
    result, summary = _run(scenario_data, "paper_s3_walk", scheme)
    assert summary["completed"] and summary["cop_min_margin_m"] >= -COP_TOL
    assert abs(summary["cp_final_m"][1] - 0.6) < 0.02  # ends on the left foot, shifted 0.5 m
    if scheme == "rcl":
        assert summary["mpc_failures"] == 0 and summary["tube_max_gauge"] <= 1 + 1e-9


def test_closed_form_period_matches_tick_by_tick(scenario_data):
    a, _ = _run(scenario_data, "paper_s2_uncertainty", "rcl")
    b, _ = _run(scenario_data, "paper_s2_uncertainty", "rcl", closed_form=False)
    for key in ("com", "com_velocity", "cop", "reference", "tube_gauge", "support_margin"):
        np.testing.assert_allclose(a.log[key], b.log[key], atol=1e-9, err_msg=key)


@pytest.mark.parametrize("scheme", ["ol", "rcl"])
def test_monte_carlo_random_uncertainty_never_leaves_P(scenario_data, scheme):
    """30 seeded sequences of v uniform in W, redrawn every τ or every T, from the worst start
    (the margin boundary): the CoP stays in 𝒫 and the tracking error in Z at every tick."""
    for seed in range(30):

        def random(data, seed=seed):
            data["duration_s"] = 3.0
            data["disturbance"] = [
                {
                    "kind": "random_tau" if seed % 2 else "random_T",
                    "start_s": 0.0,
                    "end_s": 3.0,
                    "seed": seed,
                }
            ]

        result, summary = _run(scenario_data, "paper_s2_uncertainty", scheme, random)
        assert summary["completed"], (seed, summary["stop_reason"])
        assert summary["cop_min_margin_m"] >= -COP_TOL, seed
        assert summary["tube_max_gauge"] <= 1 + 1e-9, seed
        assert np.max(np.abs(result.log["push"][:, 1])) > 30.0  # draws do reach large pushes


@pytest.mark.parametrize("scheme", ["ol", "rcl"])
def test_model_error_in_the_tube_keeps_the_cop_in_P(scenario_data, scheme):
    """A LIPM that also realises an unmodelled CoP error g ∈ 𝒩 each τ (as the full body does):
    with the tube built from W ⊕ 𝒩 the realised CoP stays in 𝒫 and δ in Z; building it from W
    alone (the paper's compensated n) lets the error leave Z."""

    def with_error(data, in_tube=True):
        data["uncertainty"]["model_error_x_m"] = [-0.004, 0.004]
        data["uncertainty"]["model_error_y_m"] = [-0.004, 0.004]
        data["uncertainty"]["model_error_in_tube"] = in_tube
        data["plant"]["model_error"] = True
        data["plant"]["seed"] = 7

    result, summary = _run(scenario_data, "paper_s2_uncertainty", scheme, with_error)
    assert summary["completed"] and summary["cop_min_margin_m"] >= -COP_TOL
    assert summary["tube_max_gauge"] <= 1 + 1e-9
    naive, _ = _run(scenario_data, "paper_s2_uncertainty", scheme, lambda d: with_error(d, False))
    assert naive.log["tube_gauge"].max() > 1.0  # (∞ when δ leaves the flat Z of W on x)
    b, _ = _run(scenario_data, "paper_s2_uncertainty", scheme, with_error, closed_form=False)
    np.testing.assert_allclose(b.log["cop"], result.log["cop"], atol=1e-12)
