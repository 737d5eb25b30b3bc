"""The shipped models. Add a module here and list it in ``MODEL_MODULES`` to ship a new one."""

from importlib import import_module

MODEL_MODULES = ("compass_gait", "pendulum", "compass_gait_torso", "five_link", "kneed_walker")
#: The model the command line uses when none is named (the manifest's ``"default_model"``).
DEFAULT_MODEL = MODEL_MODULES[0]


def load(name: str):
    """The :class:`~symbolic.mechanism.Mechanism` declared by ``symbolic/models/<name>.py``."""
    if name not in MODEL_MODULES:
        raise ValueError(f"unknown model {name!r}; known: {', '.join(MODEL_MODULES)}")
    return import_module(f"{__name__}.{name}").MODEL


def all_models():
    """Every shipped :class:`~symbolic.mechanism.Mechanism`, in ``MODEL_MODULES`` order."""
    return [load(n) for n in MODEL_MODULES]
