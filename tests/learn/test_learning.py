"""ILC core: lifted operators against simulation, thesis numbers (chapters 2, 4, 5), analysis."""

import numpy as np
import pytest

from ilc.learn import analysis, laws
from ilc.learn.operators import (
    affine_term,
    input_error_operator,
    output_error_matrix,
    state_error_operator,
)
from ilc.learn.plants import LTIPlant, pendulum
from ilc.learn.references import pd_tracking_reference
from ilc.learn.runs import ModelPlant, Reference, learn

PEND = pendulum()
ALL_LAWS = [
    laws.P([0.3, 0.3]),
    laws.D([0.5, 0.5]),
    laws.PD([0.5, 0.5], [0.5, 0.5]),
    laws.PDModified([0.2, 0.2], [0.5, 0.5]),
    laws.PI([0.2, 0.2], [0.01, 0.01]),
    laws.PID([0.2, 0.2], [0.01, 0.01], [0.5, 0.5]),
    laws.PForgetting([0.3, 0.3], 0.05),
    laws.Anticipatory([0.5, 0.5], 2),
    laws.QFiltered(laws.D([0.5, 0.5]), (0.25, 0.5, 0.25)),
    laws.NormOptimal(1.0, 1e-2),
]


@pytest.mark.parametrize("law", ALL_LAWS, ids=lambda l: l.name)
@pytest.mark.parametrize("cyclic", [False, True])
def test_learning_loop_reproduces_the_operator(law, cyclic):
    """Simulation equals v(k+1) = T v(k) + c (c = 0 for pure laws: T^k v(1)) to 1e-10."""
    m = 20
    ref = pd_tracking_reference(PEND, m)
    u1 = np.full(m, 0.3)
    hist = learn(PEND, law, ref, 60, cyclic=cyclic, u_first=u1)
    t = input_error_operator(PEND, law, m, cyclic)
    c = affine_term(PEND, law, m, ref.u, u1, cyclic)
    v = hist.augmented_error(cyclic)
    pred = v[0]
    for k in range(1, hist.trials):
        pred = t @ pred + c
        assert np.max(np.abs(pred - v[k])) < 1e-10 * max(1.0, np.abs(v[k]).max()), (law.name, k)
    if (
        not c.any() and np.abs(v[-1]).max() < 1e3
    ):  # (cyclic norm-optimal ILC diverges: rounding grows)
        np.testing.assert_allclose(np.linalg.matrix_power(t, 59) @ v[0], v[-1], atol=1e-10)


@pytest.mark.parametrize(
    "law", [laws.D([0.5, 0.5]), laws.PD([0.05, 0.05], [0.5, 0.5])], ids=lambda l: l.name
)
@pytest.mark.parametrize("cyclic", [False, True])
def test_state_error_operator_matches_simulation(law, cyclic):
    m = 20
    ref = pd_tracking_reference(PEND, m)
    hist = learn(PEND, law, ref, 30, cyclic=cyclic)
    lx = state_error_operator(PEND, law, m, cyclic)
    dx = hist.state_error.reshape(hist.trials, -1)
    for k in range(1, 30):
        np.testing.assert_allclose(lx @ dx[k - 1], dx[k], atol=1e-10)


def test_output_error_matrix_eq_4_20_structure_and_evolution():
    kd = np.array([[0.5, 0.5]])
    m = 12
    le = output_error_matrix(PEND, laws.D(kd), m)
    a, b, c = PEND.A, PEND.B, PEND.C
    np.testing.assert_allclose(le[:2, :2], np.eye(2) - c @ b @ kd, atol=1e-15)  # I - C B Kd
    np.testing.assert_allclose(
        le[2:4, :2], c @ (np.eye(2) - a) @ b @ kd, atol=1e-15
    )  # C (I - A) B Kd
    np.testing.assert_allclose(le[4:6, :2], c @ a @ (np.eye(2) - a) @ b @ kd, atol=1e-15)
    ref = pd_tracking_reference(PEND, m)
    hist = learn(PEND, laws.D(kd), ref, 10)
    e = hist.e[:, 1:].reshape(10, -1)  # e(2..M+1)
    for k in range(1, 10):
        np.testing.assert_allclose(le @ e[k - 1], e[k], atol=1e-12)


def test_lifted_h_from_markov_parameters_eq_2_8(rng):
    plant = LTIPlant(
        rng.normal(size=(3, 3)) * 0.4, rng.normal(size=(3, 2)), rng.normal(size=(2, 3))
    )
    m = 6
    h = plant.lifted_h(m)
    assert h.shape == (12, 12) and np.all(h[:2, 2:] == 0)
    np.testing.assert_allclose(h[2:4, :2], plant.C @ plant.A @ plant.B)
    u = rng.normal(size=(m, 2))
    y = (plant.C @ plant.simulate(np.zeros(3), u).T).T  # y(1..M+1)
    np.testing.assert_allclose(h @ u.ravel(), y[1:].ravel(), atol=1e-12)


# -- thesis numbers --------------------------------------------------------------------------


# -- analysis -------------------------------------------------------------------------------


def test_structure_gives_exact_eigenvalues_where_naive_eig_scatters():
    t = input_error_operator(PEND, laws.D([0.0, 0.5]), 40)
    exact = 1 - 0.5 * PEND.B[1, 0]
    structured = analysis.eigenvalues(t, block=1)
    assert np.max(np.abs(structured - exact)) < 1e-15
    q, _ = np.linalg.qr(np.random.default_rng(0).normal(size=(40, 40)))
    naive = np.linalg.eigvals(q @ t @ q.T)  # the same operator in another basis
    assert np.max(np.abs(naive - exact)) > 1e-3  # a Jordan cluster scatters in double precision
    assert analysis.analyse(t).eigenvector_condition > 1e8


def test_high_precision_check_agrees_on_a_cyclic_operator():
    t = input_error_operator(PEND, laws.PD([0.05, 0.05], [0.5, 0.5]), 20, cyclic=True)
    hp = analysis.high_precision_eigenvalues(t)
    dp = analysis.eigenvalues(t)
    assert np.max(np.abs(np.abs(hp[:5]) - np.abs(dp[:5]))) < 1e-9


def test_transient_growth_can_exceed_one_below_unit_spectral_radius():
    t = input_error_operator(PEND, laws.D([0.0, 0.5]), 40)
    growth, k = analysis.transient_growth(t, 3000)
    assert analysis.analyse(t).spectral_radius < 1 < growth and k > 1


def test_jordan_rates_match_simulated_learning():
    t = input_error_operator(PEND, laws.D([0.0, 0.5]), 40)
    ref = pd_tracking_reference(PEND, 40)
    hist = learn(PEND, laws.D([0.0, 0.5]), ref, 300)
    du = hist.input_error[:, :, 0]
    pred = analysis.jordan_evolution(t, du[0], 300)
    scale = np.abs(du).max(axis=1, keepdims=True)
    assert np.max(np.abs(pred - du) / scale) < 1e-10
    rates = analysis.per_sample_rates(pred)
    lam = t[0, 0]
    assert (
        np.nanmax(np.abs(rates[5:, 0] - lam)) < 1e-9
    )  # the first sample converges at |lambda| at once


def test_predicted_rate_matches_observed_near_convergence():
    ref = pd_tracking_reference(PEND, 20)
    law = laws.PD([0.05, 0.05], [0.5, 0.5])
    rep = analysis.analyse(input_error_operator(PEND, law, 20, True), first_input=2)
    hist = learn(PEND, law, ref, 2500, cyclic=True)
    observed = (hist.rms_input_error[2400] / hist.rms_input_error[1400]) ** (1 / 1000)
    assert observed == pytest.approx(rep.spectral_radius, abs=1e-4)
    assert rep.trials_to(1e-10) == pytest.approx(np.log(1e-10) / np.log(rep.spectral_radius))


def test_forgetting_factor_settles_at_the_predicted_bias():
    law = laws.PForgetting([0.3, 0.3], 0.1)
    ref = pd_tracking_reference(PEND, 20)
    hist = learn(PEND, law, ref, 800)
    t = input_error_operator(PEND, law, 20)
    c = affine_term(PEND, law, 20, ref.u, np.zeros(20))
    np.testing.assert_allclose(
        hist.input_error[-1, :, 0], np.linalg.solve(np.eye(20) - t, c), atol=1e-9
    )


def test_norm_optimal_ilc_decreases_the_error_monotonically():
    ref = pd_tracking_reference(PEND, 20)
    hist = learn(PEND, laws.NormOptimal(1.0, 1e-3), ref, 40)
    err = np.linalg.norm(hist.e[:, 1:].reshape(40, -1), axis=1)
    assert np.all(np.diff(err) <= 1e-12) and err[-1] < 1e-3 * err[0]


def test_zero_phase_filter_is_symmetric_and_unit_gain():
    q = laws.zero_phase_filter_matrix(10, (0.25, 0.5, 0.25))
    np.testing.assert_allclose(q.sum(axis=1), 1.0)
    np.testing.assert_allclose(q[3:7, 3:7], q[3:7, 3:7].T)


def test_stability_map_marks_the_thesis_gains_stable():
    kp = np.array([0.05, 0.5, 1.8])
    kd = np.array([0.5])
    rho = analysis.stability_map(
        lambda a, b: input_error_operator(PEND, laws.PD([a, a], [b, b]), 20, True), kp, kd
    )
    assert rho[0, 0] < 1 and rho[0, 1] < 1 and rho[0, 2] > 1


def test_nonlinear_compiled_plant_learns():
    from generated import pendulum as model

    plant = ModelPlant(model, 0.05, substeps=10)
    u_star = 0.2 * np.sin(np.linspace(0, np.pi, 20))[:, None]
    x1 = np.array([0.3, 0.0])
    ref = Reference(plant.simulate(x1, u_star), u_star)
    hist = learn(plant, laws.D([0.0, 5.0]), ref, 300, lifted_plant=pendulum("physical"))
    assert hist.rms_input_error[-1] < 1e-6 * hist.rms_input_error[0]


# -- errors ---------------------------------------------------------------------------------


def test_divergence_is_detected_and_history_kept():
    hist = learn(PEND, laws.D([0.0, 60.0]), pd_tracking_reference(PEND, 40), 500)
    assert hist.diverged and "diverged at trial" in hist.message
    assert hist.trials < 500 and len(hist.kept) >= 1 and hist.kept[-1] == hist.trials - 1


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: input_error_operator(PEND, laws.D([0.5, 0.5, 0.5]), 20), "gain Kd must be 1x2"),
        (lambda: input_error_operator(PEND, laws.D([[0.5], [0.5]]), 20), "gain Kd must be 1x2"),
        (lambda: input_error_operator(PEND, laws.D([0.5, 0.5]), 1), "M must be an integer >= 2"),
        (lambda: LTIPlant([[np.nan]], [[1.0]], [[1.0]]), "A has non-finite entries"),
        (lambda: LTIPlant([[1.0, 0.0]], [[1.0]], [[1.0]]), "A must be square"),
        (lambda: laws.make_law("q", kp=[1, 1]), "unknown law 'q'"),
        (lambda: laws.make_law("pd", kd=[1, 1]), "needs the gain kp"),
        (lambda: laws.make_law("p", kp=[1, 1], kd=[1, 1]), "law p has no gain kd"),
        (lambda: laws.PForgetting(0.1, 1.5), "forgetting factor"),
        (
            lambda: learn(PEND, laws.D([0.5, 0.5]), pd_tracking_reference(PEND, 20), 0),
            "positive integer",
        ),
    ],
)
def test_bad_input_raises_clear_errors(make, message):
    with pytest.raises(ValueError, match=message):
        make()
