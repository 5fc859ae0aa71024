"""Type hints of the extension module (python/src): the flat calls the package wraps.

Use the package's functions (``metamer.reconstruct`` and the rest); these take flat
C-contiguous float64 arrays and return dicts of arrays.
"""

from typing import Dict, List, Optional, Sequence, Tuple, TypedDict

import numpy as np
import numpy.typing as npt

__version__: str

CurveTuple = Tuple[str, Sequence[float], Sequence[str], Sequence[Sequence[float]]]
GridRange = Tuple[float, float, float]

class Problem(TypedDict):
    """What every call names about the problem (``metamer._problem`` builds it)."""

    response: str
    basis: str
    constraints: Sequence[str]
    mode: str
    eps: Optional[float]
    rel_eps: Optional[float]
    max_steps: int
    order: str
    solver: str
    wavelengths: Optional[Sequence[float]]
    grid_range: Optional[GridRange]
    dual_basis: bool
    fallback: bool
    luminance: str
    response_curves: Optional[CurveTuple]
    basis_curves: Optional[CurveTuple]
    illuminant_curves: Optional[CurveTuple]

def reconstruct(
    rgb: npt.NDArray[np.float64],
    *,
    problem: Problem,
    rgb_space: str,
    raise_invalid: bool,
    keep: Sequence[str],
    single: bool,
    lead: Sequence[int],
) -> Dict[str, object]: ...
def delta_e(
    target: npt.NDArray[np.float64], achieved: npt.NDArray[np.float64], *, problem: Problem
) -> npt.NDArray[np.float64]: ...
def slices(
    at_nm: Sequence[float],
    *,
    file: Optional[str],
    pixels: Optional[np.ndarray],
    encoded: bool,
    stride: int,
    problem: Problem,
) -> Dict[str, object]: ...
def read_cube(path: str, *, band_wavelengths: Optional[Sequence[float]]) -> Dict[str, object]: ...
def evaluate(
    values: npt.NDArray[np.float32],
    wavelengths: Sequence[float],
    *,
    kind: str,
    methods: Sequence[str],
    second_light: str,
    problem: Problem,
) -> Dict[str, object]: ...
def method(
    name: str, rgb: npt.NDArray[np.float64], *, rel_eps: Optional[float], rgb_space: str
) -> Dict[str, object]: ...
def envelope(
    rgb: npt.NDArray[np.float64], *, problem: Problem, rgb_space: str, window_nm: Optional[float]
) -> List[Dict[str, object]]: ...
def mismatch(
    spectra: npt.NDArray[np.float64],
    *,
    viewings: Sequence[Tuple[str, str, str]],
    wavelengths: Optional[Sequence[float]],
    grid_range: Optional[GridRange],
) -> List[Dict[str, object]]: ...
def catalogue() -> Dict[str, List[Tuple[str, str]]]: ...
def builtin_curves(kind: str, name: str) -> CurveTuple: ...
