"""`make_law`: every law of ilc.learn.laws by name, and its options checked in one line."""

import numpy as np
import pytest

from ilc.errors import InputError
from ilc.learn import laws, plants

PENDULUM = plants.pendulum()
K = [0.0, 0.5]


@pytest.mark.parametrize(
    "name, options, cls",
    [
        ("p", dict(kp=K), laws.P),
        ("d", dict(kd=K), laws.D),
        ("pd", dict(kp=K, kd=K), laws.PD),
        ("pdm", dict(kp=K, kd=K), laws.PDModified),
        ("pi", dict(kp=K, ki=K), laws.PI),
        ("pid", dict(kp=K, ki=K, kd=K), laws.PID),
        ("p-forgetting", dict(kp=K, gamma=0.1), laws.PForgetting),
        ("anticipatory", dict(kp=K, shift=2), laws.Anticipatory),
        ("q-filter", dict(kp=K, kd=K), laws.QFiltered),
        ("q-filter", dict(kd=K, inner="d", q_kernel=[0.1, 0.8, 0.1]), laws.QFiltered),
        ("norm-optimal", {}, laws.NormOptimal),
        ("norm-optimal", dict(q_weight=2.0, r_weight=0.1), laws.NormOptimal),
    ],
)
def test_every_law_by_name(name, options, cls):
    law = laws.make_law(name, **options)
    assert isinstance(law, cls)
    lifted = law.lifted(PENDULUM, 6)
    assert lifted.gain.shape == (6, 14) and np.all(np.isfinite(lifted.gain))


def test_names_cover_the_library_and_the_old_names_are_unchanged():
    assert laws.LAW_NAMES[:4] == ("p", "d", "pd", "pdm")
    assert set(laws.LAW_NAMES) == {
        "p", "d", "pd", "pdm", "pi", "pid", "p-forgetting", "anticipatory", "q-filter",
        "norm-optimal",
    }  # fmt: skip
    old = laws.PD(K, K).lifted(PENDULUM, 5)
    new = laws.make_law("PD", kp=K, kd=K).lifted(PENDULUM, 5)
    np.testing.assert_array_equal(old.gain, new.gain)


def test_q_filter_wraps_its_inner_law_with_its_kernel():
    law = laws.make_law("q-filter", kd=K, inner="d", q_kernel=[0.2, 0.6, 0.2])
    assert isinstance(law.inner, laws.D) and law.kernel == (0.2, 0.6, 0.2)
    assert law.name == "Q-filtered D"
    default = laws.make_law("q-filter", kp=K, kd=K)
    assert isinstance(default.inner, laws.PD) and default.kernel == laws.DEFAULT_Q_KERNEL


@pytest.mark.parametrize(
    "name, options, message",
    [
        ("q", dict(kp=K), "unknown law 'q'"),
        ("p", dict(kp=K, kd=K), "law p has no gain kd (it uses kp)"),
        ("pd", dict(kd=K), "needs the gain kp"),
        ("pi", dict(kp=K), "law pi needs the gain ki"),
        ("pid", dict(kp=K, ki=K), "law pid needs the gain kd"),
        ("pd", dict(kp=K, kd=K, ki=K), "law pd has no gain ki"),
        ("p-forgetting", dict(kp=K), "needs the option gamma"),
        ("p-forgetting", dict(kp=K, gamma=1.0), "gamma must be in [0, 1)"),
        ("p", dict(kp=K, gamma=0.5), "law p has no option gamma"),
        ("anticipatory", dict(kp=K), "needs the option shift"),
        ("anticipatory", dict(kp=K, shift=-1), "non-negative integer"),
        ("d", dict(kd=K, shift=1), "law d has no option shift"),
        ("q-filter", dict(kd=K), "law q-filter around pd needs the gain kp"),
        ("q-filter", dict(kd=K, inner="q-filter"), "unknown inner law 'q-filter'"),
        ("q-filter", dict(kd=K, inner="nope"), "unknown inner law 'nope'"),
        ("q-filter", dict(kp=K, kd=K, q_kernel=[0.5, 0.5]), "symmetric kernel of odd length"),
        ("q-filter", dict(kp=K, kd=K, q_kernel=[-1, 3, -1]), "non-negative"),
        ("d", dict(kd=K, inner="d"), "law d has no option inner"),
        ("d", dict(kd=K, q_kernel=[1]), "law d has no option q_kernel"),
        ("norm-optimal", dict(kp=K), "law norm-optimal has no gain kp"),
        ("norm-optimal", dict(r_weight=0.0), "weights must be positive"),
        ("norm-optimal", dict(q_weight=-1.0), "weights must be positive"),
        ("p", dict(kp=K, bogus=1), "no option 'bogus'"),
    ],
)
def test_bad_options_are_refused_in_one_line(name, options, message):
    with pytest.raises(InputError) as info:
        laws.make_law(name, **options)
    assert message in str(info.value) and "\n" not in str(info.value)
