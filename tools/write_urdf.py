"""Write ``examples/kneed_walker.urdf`` and ``examples/rabbit.urdf`` from the shipped defaults.

Run ``python tools/write_urdf.py`` (``--check`` compares instead of writing); the tests check
that the committed files equal a fresh write.

Both files are planar serial chains in the URDF's ``x``-``z`` plane (``x`` forward, ``z`` up)
rooted at a massless ``ground`` link at the stance foot, every joint about ``-y`` (anticlockwise
in the ``x``-``z`` picture, as the ground frame's angles). At ``q = 0`` the robot stands
straight. Lengths and centres of mass are sums of the declared defaults, computed exactly.

* Kneed walker: its joints are exactly the shipped coordinates (``ankle = q1``, ``hip = q2``,
  ``knee = q3``). Its point masses are links (zero inertia) on fixed joints.
* RABBIT: the swing femur hangs from the torso (the swing hip motor's two bodies), so the
  joint ``hip_swing`` is ``q4 - q3``; the others are ``q1, q2, q3, q5``
  (:data:`RABBIT_FROM_SHIPPED`).
"""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

from symbolic.models import five_link, kneed_walker

ROOT = Path(__file__).resolve().parent.parent
AXIS = "0 -1 0"

# URDF joint angles = RABBIT_FROM_SHIPPED @ (q1, ..., q5) of symbolic/models/five_link.py.
RABBIT_FROM_SHIPPED = (
    (1, 0, 0, 0, 0),
    (0, 1, 0, 0, 0),
    (0, 0, 1, 0, 0),
    (0, 0, -1, 1, 0),
    (0, 0, 0, 0, 1),
)


def _defaults(module) -> dict[str, Fraction]:
    return {p.name: Fraction(repr(p.default)) for p in module.PARAMETERS}


def _fmt(x: Fraction) -> str:
    """``x`` as an exact decimal (the defaults' sums have finite decimal expansions)."""
    sign, x = ("-" if x < 0 else ""), abs(x)
    digits = 0
    while (x * 10**digits).denominator != 1:
        digits += 1
        if digits > 30:
            raise ValueError(f"{x} has no short decimal")
    if digits == 0:
        return f"{sign}{x.numerator}"
    text = str(x.numerator * 10**digits // x.denominator).rjust(digits + 1, "0")
    return f"{sign}{text[:-digits]}.{text[-digits:]}"


def _link(name: str, mass: Fraction = Fraction(0), z: Fraction = Fraction(0), inertia=None):
    if mass == 0:
        return f'  <link name="{name}"/>'
    i = _fmt(inertia if inertia is not None else Fraction(0))
    return "\n".join(
        [
            f'  <link name="{name}">',
            "    <inertial>",
            f'      <origin xyz="0 0 {_fmt(z)}" rpy="0 0 0"/>',
            f'      <mass value="{_fmt(mass)}"/>',
            f'      <inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/>',
            "    </inertial>",
            "  </link>",
        ]
    )


def _joint(name: str, kind: str, parent: str, child: str, z: Fraction = Fraction(0)) -> str:
    lines = [
        f'  <joint name="{name}" type="{kind}">',
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        f'    <origin xyz="0 0 {_fmt(z)}" rpy="0 0 0"/>',
    ]
    if kind == "revolute":
        lines += [
            f'    <axis xyz="{AXIS}"/>',
            '    <limit lower="-3.14159" upper="3.14159" effort="1000" velocity="100"/>',
        ]
    return "\n".join([*lines, "  </joint>"])


def _robot(name: str, comment: str, parts: list[str]) -> str:
    head = ['<?xml version="1.0"?>', f"<!-- {comment} Written by tools/write_urdf.py. -->"]
    return "\n".join([*head, f'<robot name="{name}">', *parts, "</robot>", ""])


def kneed_walker_urdf() -> str:
    """The kneed walker (symbolic/models/kneed_walker.py) at its default parameters."""
    p = _defaults(kneed_walker)
    shank, thigh = p["a1"] + p["b1"], p["a2"] + p["b2"]
    parts = [
        _link("ground"),
        _joint("ankle", "revolute", "ground", "stance_leg"),
        _link("stance_leg", p["m_s"], p["a1"]),
        _joint("stance_thigh_mass", "fixed", "stance_leg", "stance_thigh", shank + p["a2"]),
        _link("stance_thigh", p["m_t"]),
        _joint("pelvis_mass", "fixed", "stance_leg", "pelvis", shank + thigh),
        _link("pelvis", p["m_h"]),
        _joint("hip", "revolute", "pelvis", "swing_thigh"),
        _link("swing_thigh", p["m_t"], -p["b2"]),
        _joint("knee", "revolute", "swing_thigh", "swing_shank", -thigh),
        _link("swing_shank", p["m_s"], -p["b1"]),
    ]
    return _robot("kneed_walker", "Kneed walker, McGeer 1990 / Hsu Chen 2007.", parts)


def rabbit_urdf() -> str:
    """RABBIT (symbolic/models/five_link.py) at its default parameters."""
    p = _defaults(five_link)
    parts = [
        _link("ground"),
        _joint("ankle", "revolute", "ground", "stance_tibia"),
        _link("stance_tibia", p["m_t"], p["l_t"] - p["c_t"], p["I_t"]),
        _joint("knee_stance", "revolute", "stance_tibia", "stance_femur", p["l_t"]),
        _link("stance_femur", p["m_f"], p["l_f"] - p["c_f"], p["I_f"]),
        _joint("hip_stance", "revolute", "stance_femur", "torso", p["l_f"]),
        _link("torso", p["m_T"], p["c_T"], p["I_T"]),
        _joint("hip_swing", "revolute", "torso", "swing_femur"),
        _link("swing_femur", p["m_f"], -p["c_f"], p["I_f"]),
        _joint("knee_swing", "revolute", "swing_femur", "swing_tibia", -p["l_f"]),
        _link("swing_tibia", p["m_t"], -p["c_t"], p["I_t"]),
    ]
    return _robot("rabbit", "RABBIT, Chevallereau et al. 2003, Table 1.", parts)


FILES = {"kneed_walker.urdf": kneed_walker_urdf, "rabbit.urdf": rabbit_urdf}


def main(argv: list[str]) -> int:
    """Write (or with ``--check`` compare) every file of :data:`FILES`; 1 if one differs."""
    stale = []
    for name, write in FILES.items():
        path = ROOT / "examples" / name
        text = write()
        if "--check" in argv:
            if not path.is_file() or path.read_text() != text:
                stale.append(name)
        else:
            path.parent.mkdir(exist_ok=True)
            path.write_text(text)
    for name in stale:
        print(f"examples/{name} differs from tools/write_urdf.py's output", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
