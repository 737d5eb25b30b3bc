"""SymPy derivation of planar mechanisms and CasADi code generation (build time only).

Data flow: ``models/`` (declarations) -> :mod:`.derivation` (Lagrangian mechanics) ->
:mod:`.to_casadi` (expression conversion) -> :mod:`.codegen` (C sources and manifest in
``generated/``). Nothing at run time imports this package.
"""

from .derivation import Derivation, derive
from .mechanism import Link, Mechanism, Parameter, PointMass, Walking
from .urdf import URDFError, from_urdf

__all__ = ["Derivation", "derive", "Link", "Mechanism", "Parameter", "PointMass", "Walking"]
__all__ += ["URDFError", "from_urdf"]
