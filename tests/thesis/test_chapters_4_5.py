"""Thesis numbers of chapters 4 and 5, each test citing its section."""

import numpy as np
import pytest

from ilc.learn import analysis, laws
from ilc.learn.operators import (
    input_error_operator,
    theorem_5_1_eigenvector,
)
from ilc.learn.plants import pendulum, siso
from ilc.learn.references import pd_tracking_reference
from ilc.learn.runs import learn

PEND = pendulum()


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
