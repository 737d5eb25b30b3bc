"""The points of a linear gain map (``ilc sweep gains``): one lifted error operator each.

A point ``{"kp": a, "kd": b}`` is the law with the gain vectors ``a [1, ..., 1]`` and
``b [1, ..., 1]`` (one entry per output, as in thesis fig. 5.21; a plant of several inputs
takes ``a pinv(C B)`` and ``b pinv(C B)``) on a linear plant: one of the registry
(:func:`ilc.learn.plants.registry`: the pendulum of section 4.7, the first-order plant of
section 4.6), or a generated model linearised about its equilibrium and discretised at a
sample time (``model:NAME``). Its
result is what ``ilc analyse`` prints for the same problem: the error operator's spectral
radius and largest singular value, and its transient growth ``max_k ||T^k||``.
"""

from __future__ import annotations

import functools
import json

import numpy as np

from ilc.errors import InputError
from ilc.learn import analysis, laws, plants
from ilc.learn.operators import input_error_operator

MODEL_PREFIX = plants.MODEL_PREFIX
DEFAULT_MAX_POWER = 3000  # as ``ilc analyse``


def linear_settings(
    plant: str,
    law: str,
    samples: int,
    cyclic: bool,
    input_convention: str = "thesis",
    sample_time=None,
    law_options=None,
    max_power: int = DEFAULT_MAX_POWER,
) -> dict:
    """The JSON settings of a gain map (what defines it), checked by building its plant.

    Raises
    ------
    InputError
        For an unknown plant or model, a model without a sample time, or bad samples.
    """
    settings = {
        "plant": plant,
        "law": law,
        "samples": int(samples),
        "cyclic": bool(cyclic),
        "input_convention": input_convention,
        "sample_time": None if sample_time is None else float(sample_time),
        "law_options": {k: v for k, v in (law_options or {}).items() if v is not None},
        "max_power": int(max_power),
    }
    plant_of(settings)
    plants.check_samples(settings["samples"])
    return settings


def plant_of(settings: dict) -> plants.LTIPlant:
    """The settings' plant (built once per process)."""
    return _plant(json.dumps(settings, sort_keys=True))


@functools.lru_cache(maxsize=8)
def _plant(key: str) -> plants.LTIPlant:
    settings = json.loads(key)
    return plants.make_plant(
        settings["plant"], settings["input_convention"], settings["sample_time"]
    )


def law_gains(settings: dict):
    """The gains of ``kp, kd`` that the settings' law takes (e.g. ``("kd",)`` for ``d``).

    Raises
    ------
    InputError
        If the law takes neither.
    """
    inner = settings["law_options"].get("inner", laws.DEFAULT_INNER_LAW)
    required, optional = laws._law_uses(settings["law"], inner)
    used = tuple(g for g in ("kp", "kd") if g in required + optional)
    if not used:
        raise InputError(f"law {settings['law']} takes no kp or kd: it has no gain map")
    return used


def gain_direction(plant: plants.LTIPlant):
    """The gain at scale 1: ``[1, ..., 1]`` (one per output) for one input, as thesis fig.
    5.21; for several inputs ``pinv(C B)``, the inverse of the first-sample response, shape
    (p, q)."""
    if plant.p == 1:
        return [1.0] * plant.q
    return np.linalg.pinv(plant.C @ plant.B)


def law_at(settings: dict, kp: float, kd: float) -> laws.UpdateLaw:
    """The law at gain scales ``(kp, kd)``: each times :func:`gain_direction` (a gain the
    law does not take is left out)."""
    unit = np.asarray(gain_direction(plant_of(settings)))
    given = {"kp": (float(kp) * unit).tolist(), "kd": (float(kd) * unit).tolist()}
    gains = {g: given[g] for g in law_gains(settings)}
    return laws.make_law(settings["law"], **gains, **settings["law_options"])


def gains_point(settings: dict, point: dict) -> dict:
    """One point of the map: the error operator's spectrum and transient growth.

    Returns
    -------
    dict
        ``spectral_radius``, ``sigma_max``, ``transient_growth`` (``max_k ||T^k||_2``),
        ``transient_growth_power`` (its ``k``) and ``status``: ``ok`` if the spectral
        radius is below 1, else ``diverged``.
    """
    plant = plant_of(settings)
    law = law_at(settings, point["kp"], point["kd"])
    cyclic = settings["cyclic"]
    t = input_error_operator(plant, law, settings["samples"], cyclic=cyclic)
    rep = analysis.analyse(t, block=plant.p, first_input=plant.n if cyclic else 0)
    growth, at_power = analysis.transient_growth(t, max_power=settings["max_power"])
    radius = float(rep.spectral_radius)
    return {
        "spectral_radius": radius,
        "sigma_max": float(rep.sigma_max),
        "transient_growth": float(growth),
        "transient_growth_power": int(at_power),
        "status": "ok" if radius < 1.0 else "diverged",
    }
