"""Type hints of the extension module (python/src): the flat calls the package wraps.

Use the package's functions (``metamer.reconstruct`` and the rest); these take flat
C-contiguous float64 arrays and return dicts of arrays.
"""

from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

CurveTuple = Tuple[str, Sequence[float], Sequence[str], Sequence[Sequence[float]]]
GridRange = Tuple[float, float, float]

def reconstruct(
    rgb: npt.NDArray[np.float64],
    *,
    response: str,
    basis: str,
    constraints: Sequence[str],
    mode: str,
    eps: Optional[float],
    rel_eps: Optional[float],
    max_steps: int,
    order: str,
    solver: str,
    wavelengths: Optional[Sequence[float]],
    grid_range: Optional[GridRange],
    dual_basis: bool,
    fallback: bool,
    rgb_space: str,
    raise_invalid: bool,
    response_curves: Optional[CurveTuple] = None,
    basis_curves: Optional[CurveTuple] = None,
    illuminant_curves: Optional[CurveTuple] = None,
) -> Dict[str, object]: ...
def delta_e(
    target: npt.NDArray[np.float64],
    achieved: npt.NDArray[np.float64],
    *,
    response: str,
    mode: str,
    wavelengths: Optional[Sequence[float]],
    grid_range: Optional[GridRange],
    response_curves: Optional[CurveTuple] = None,
    illuminant_curves: Optional[CurveTuple] = None,
) -> npt.NDArray[np.float64]: ...
def method(
    name: str, rgb: npt.NDArray[np.float64], *, rel_eps: Optional[float], rgb_space: str
) -> Dict[str, object]: ...
def envelope(
    rgb: npt.NDArray[np.float64],
    *,
    response: str,
    constraints: Sequence[str],
    mode: str,
    wavelengths: Optional[Sequence[float]],
    grid_range: Optional[GridRange],
    rgb_space: str,
    window_nm: Optional[float],
    response_curves: Optional[CurveTuple] = None,
    illuminant_curves: Optional[CurveTuple] = None,
) -> Dict[str, object]: ...
def mismatch(
    spectra: npt.NDArray[np.float64],
    *,
    viewings: Sequence[Tuple[str, str, str]],
    wavelengths: Optional[Sequence[float]],
    grid_range: Optional[GridRange],
) -> List[Dict[str, object]]: ...
def catalogue() -> Dict[str, List[Tuple[str, str]]]: ...
def builtin_curves(kind: str, name: str) -> CurveTuple: ...
def slices(
    at_nm: Sequence[float],
    *,
    file: Optional[str],
    pixels: Optional[np.ndarray],
    encoded: bool,
    stride: int,
    response: str,
    basis: str,
    constraints: Sequence[str],
    mode: str,
    eps: Optional[float],
    rel_eps: Optional[float],
    max_steps: int,
    order: str,
    solver: str,
    wavelengths: Optional[Sequence[float]],
    grid_range: Optional[GridRange],
    dual_basis: bool,
    fallback: bool,
    response_curves: Optional[CurveTuple] = None,
    basis_curves: Optional[CurveTuple] = None,
    illuminant_curves: Optional[CurveTuple] = None,
) -> Dict[str, object]: ...
