"""Type stubs of the compiled extension ``blade._blade`` (use the ``blade`` package's names)."""

from os import PathLike
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Vec = npt.NDArray[np.float64]
_Mat = npt.NDArray[np.float64]
_In = Union[npt.ArrayLike, Sequence[float]]

class Model:
    """A model with its parameters: ``Model("lag_flap", gamma=0.349)``; see ``blade.Model``."""

    def __new__(cls, name: Optional[str] = None, *, blade: Optional[Union[str, "PathLike[str]"]] = None, segments: Optional[int] = None, **params: Union[float, str]) -> "Model": ...
    @property
    def _blade(self) -> Optional[Tuple[str, Optional[int]]]: ...
    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    def set(self, **params: Union[float, str]) -> None:
        """Sets parameters (SI numbers or strings with a unit); a bad one changes nothing."""
    def param(self, name: str) -> float:
        """The value of one parameter (SI)."""
    def mass_matrix(self, q: _In, t: float = 0.0) -> _Mat:
        """``M(t, q)``, ``dof x dof``."""
    def forces(self, q: _In, qd: _In, t: float = 0.0) -> _Vec:
        """``F(t, q, q')`` without external forces."""
    def acceleration(self, q: _In, qd: _In, t: float = 0.0, qext: Optional[_In] = None) -> _Vec:
        """``q''`` solving ``M q'' = F + qext``."""
    def jacobian_q(self, q: _In, qd: _In, t: float = 0.0) -> _Mat:
        """``dF/dq``, ``dof x dof``."""
    def jacobian_qd(self, q: _In, qd: _In, t: float = 0.0) -> _Mat:
        """``dF/dq'``, ``dof x dof``."""
    def energies(self, q: _In, qd: _In, t: float = 0.0) -> Tuple[float, float, float]:
        """``(kinetic, potential, jacobi)`` in J."""
    def rhs(self, t: float, y: _In) -> _Vec:
        """``[q', q'']`` at ``y = [q, q']``, unforced: ``scipy.integrate.solve_ivp(m.rhs, ...)``."""
    def _info_json(self) -> str: ...

_Speeds = Union[str, _In]

def _models_json() -> str: ...
def _defaults() -> Dict[str, Any]: ...
def _simulate(
    model: Optional[str] = None,
    case: Optional[Union[str, PathLike[str]]] = None,
    method: Optional[str] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    samples: Optional[int] = None,
    t_end: Optional[float] = None,
    **params: Union[float, str],
) -> Tuple[_Vec, _Mat, str]: ...
def _modes(model: Model, param: Optional[str] = None, values: Optional[_In] = None, inflow: Optional[str] = None, richardson: bool = False) -> str: ...
def _campbell(model: Model, omega: _Speeds, unit: Optional[str] = None, per_rev: Optional[int] = None) -> Tuple[str, _Mat, _Mat]: ...
def _stability(model: Model, omega: _Speeds, unit: Optional[str] = None, method: Optional[str] = None, inflow: Optional[str] = None) -> str: ...
def _periodic(model: Model, param: Optional[str] = None, values: Optional[_In] = None, inflow: Optional[str] = None, harmonics: Optional[int] = None) -> str: ...
def _linearise(model: Model) -> str: ...
def _trim(model: Model, controls: Sequence[str], thrust: Optional[float] = None, thrust_coefficient: Optional[float] = None, flapping: Optional[Sequence[Tuple[str, float, float]]] = None, loads: Optional[Sequence[Tuple[str, float]]] = None, propulsive: Optional[Tuple[float, float, str]] = None, inflow: Optional[str] = None, hold: Optional[Sequence[str]] = None) -> str: ...
def _loads(model: Model, harmonics: Optional[int] = None, inflow: Optional[str] = None, hold: Optional[Sequence[str]] = None) -> str: ...
