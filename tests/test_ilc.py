"""ILC core: lifted operators against simulation, thesis numbers (chapters 2, 4, 5), analysis."""

import json

import numpy as np
import pytest

from ilc.app.cli import main
from ilc.learn import analysis, laws
from ilc.learn.operators import (
    affine_term,
    input_error_operator,
    output_error_matrix,
    state_error_operator,
    theorem_5_1_eigenvector,
)
from ilc.learn.plants import LTIPlant, pendulum, siso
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


def test_section_4_6_siso_eigenvalue_and_bounds():
    t = input_error_operator(siso(), laws.D(0.5), 20)
    rep = analysis.analyse(t)
    assert rep.structured and rep.eigenvalues[0] == pytest.approx(0.75, abs=1e-15)  # section 4.6
    du = np.ones(20)
    norms = [np.linalg.norm(du)]
    for _ in range(400):
        du = t @ du
        norms.append(np.linalg.norm(du))
    rates = np.array(norms[1:]) / np.array(norms[:-1])
    assert np.all(rates <= rep.sigma_max + 1e-12)  # upper bound of fig. 4.8 (Corollary 4.2)
    assert np.all(rates >= 0.75 - 1e-12)  # lower bound: the eigenvalue
    assert np.all(np.diff(rates[50:]) < 0) and rates[-1] < 0.79  # tends to 0.75 from above (Jordan)
    pred = analysis.jordan_evolution(t, np.ones(20), 401)
    np.testing.assert_allclose(np.linalg.norm(pred, axis=1), norms, rtol=1e-10)


@pytest.mark.parametrize(
    "kd, printed", [([0.0, 0.5], 0.9754), ([0.5, 0.5], 0.9748), ([0.5, 0.0], 0.9994)]
)
def test_section_4_7_pendulum_eigenvalues(kd, printed):
    rep = analysis.analyse(input_error_operator(PEND, laws.D(kd), 40))
    assert abs(rep.spectral_radius - printed) < 5e-5  # sections 4.7.1.1-4.7.1.3


def test_section_4_7_case_1_reaches_machine_precision_table_4_2():
    ref = pd_tracking_reference(PEND, 40)
    hist = learn(PEND, laws.D([0.0, 0.5]), ref, 2500)
    assert (
        hist.rms_input_error[-1] < 1e-12 and hist.rms_state_error[-1] < 1e-13
    )  # Table 4-2: 1.7e-14, ~2e-15
    assert hist.rms_input_error[0] > 0.1


def test_section_5_5_1_cyclic_d_ilc():
    t = input_error_operator(PEND, laws.D([0.5, 0.5]), 20, cyclic=True)
    rep = analysis.analyse(t, first_input=2)
    assert rep.spectral_radius == pytest.approx(1.0, abs=1e-12)
    assert rep.second_ratio * rep.spectral_radius == pytest.approx(0.9749, abs=5e-5)
    expected = np.array([0.022787842232275, 0.0] + [0.223548732298620] * 20)  # eq. 5.35
    np.testing.assert_allclose(rep.dominant_eigenvector, expected, atol=1e-12)
    np.testing.assert_allclose(theorem_5_1_eigenvector(PEND, 20), expected, atol=1e-12)  # eq. 5.15
    hist = learn(PEND, laws.D([0.5, 0.5]), pd_tracking_reference(PEND, 20), 1500, cyclic=True)
    tail = hist.rms_input_error[-100:]
    assert tail[-1] > 1e-2 and np.ptp(tail) < 1e-9  # the constant offset (Corollary 5.2)
    assert np.abs(hist.state_error[-1][:, 1]).max() < 1e-6  # velocity converges


def test_section_5_5_2_and_5_5_3_cyclic_pd_ilc():
    ref = pd_tracking_reference(PEND, 20)
    rep2 = analysis.analyse(
        input_error_operator(PEND, laws.PD([0.5, 0.5], [0.5, 0.5]), 20, True), first_input=2
    )
    assert rep2.spectral_radius == pytest.approx(0.9944, abs=5e-5)
    hist = learn(PEND, laws.PD([0.5, 0.5], [0.5, 0.5]), ref, 8000, cyclic=True, keep_every=100)
    assert hist.rms_input_error[-1] < 1e-13 and hist.rms_initial_state_error[-1] < 1e-14
    rep3 = analysis.analyse(
        input_error_operator(PEND, laws.PD([0.05, 0.05], [0.5, 0.5]), 20, True), first_input=2
    )
    assert rep3.spectral_radius == pytest.approx(0.9949, abs=5e-5)
    assert rep3.second_ratio * rep3.spectral_radius == pytest.approx(0.9762, abs=5e-5)
    eq_5_37_head = [0.022851482876001, -0.000115687661548, 0.224087250705004, 0.224030418650714]
    np.testing.assert_allclose(rep3.dominant_eigenvector[:4], eq_5_37_head, atol=1e-12)
    np.testing.assert_allclose(rep3.dominant_eigenvector[-1], 0.223009902843975, atol=1e-12)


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


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            [
                "analyse",
                "--plant",
                "pendulum",
                "--law",
                "d",
                "--kd",
                "0.5,0.5,1",
                "--samples",
                "20",
            ],
            "needs 2 value",
        ),
        (
            ["analyse", "--plant", "pendulum", "--law", "d", "--kd", "0.5,0.5", "--samples", "1"],
            "M must be an integer >= 2",
        ),
        (
            ["analyse", "--plant", "pendulum", "--law", "x", "--kd", "0.5,0.5", "--samples", "20"],
            "unknown law",
        ),
        (
            ["learn", "--plant", "siso", "--law", "d", "--kd", "nan", "--trials", "5"],
            "must be finite",
        ),
    ],
)
def test_cli_bad_input(capsys, argv, message):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and message in err


def test_cli_analyse_json(capsys):
    assert (
        main(
            [
                "analyse",
                "--plant",
                "pendulum",
                "--law",
                "pd",
                "--kd",
                "0.5,0.5",
                "--kp",
                "0.05,0.05",
                "--samples",
                "20",
                "--cyclic",
                "--json",
            ]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["spectral_radius"] == pytest.approx(0.9949, abs=5e-5)
    assert len(data["eigenvalues"]) == 10 and all(len(e) == 2 for e in data["eigenvalues"])
    v = np.array(data["dominant_eigenvector"])
    assert abs(np.linalg.norm(v) - 1) < 1e-12 and v[2] > 0 and data["sigma_max"] > 0


def test_cli_learn_json_and_plots(capsys, tmp_path):
    code = main(
        [
            "learn",
            "--plant",
            "pendulum",
            "--law",
            "d",
            "--kd",
            "0,0.5",
            "--trials",
            "200",
            "--json",
            "--plot-dir",
            str(tmp_path),
        ]
    )
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and not data["diverged"] and len(data["rms_input_error"]) == 200
    assert (
        data["rms_input_error"][-1] < data["rms_input_error"][0]
        and len(data["rms_state_error"]) == 200
    )
    assert (tmp_path / "learn_rms.png").exists() and (tmp_path / "learn_tracking.png").exists()


def test_cli_learn_reports_divergence(capsys):
    code = main(
        ["learn", "--plant", "pendulum", "--law", "d", "--kd", "0,60", "--trials", "300", "--json"]
    )
    captured = capsys.readouterr()
    assert code == 1 and json.loads(captured.out)["diverged"] is True and "diverged" in captured.err


@pytest.mark.parametrize("chapter", ["chapter4", "chapter5"])
def test_chapter_experiments_quick(capsys, tmp_path, chapter):
    code = main(["experiment", chapter, "--plot-dir", str(tmp_path), "--quick", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and all(r["ok"] for r in data["results"]), [
        r for r in data["results"] if not r["ok"]
    ]
    assert len(list(tmp_path.glob("fig_*.png"))) >= 6


def test_benchmark_baselines_compute_the_same_thing():
    from ilc.app.bench import _naive_cyclic_operator, _per_sample_learning

    ref = pd_tracking_reference(PEND, 40)
    kd = np.array([[0.0, 0.5]])
    np.testing.assert_allclose(
        _per_sample_learning(PEND, kd[0], ref, 50),
        learn(PEND, laws.D(kd), ref, 51).u[-1, :, 0],
        atol=1e-12,
    )
    kd2 = np.array([[0.5, 0.5]])
    np.testing.assert_allclose(
        _naive_cyclic_operator(PEND, kd2, 20),
        input_error_operator(PEND, laws.D(kd2), 20, True),
        atol=1e-14,
    )
