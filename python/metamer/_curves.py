"""Curve sets given as data: numpy arrays, colour-science objects, or Metamer's own CurveSet.

Every public function that takes a response, basis or illuminant accepts either a built-in name
(or a CSV path) as a string, or one of these; this module turns the latter into the tuple the
extension checks with the core's own rules (strictly increasing finite wavelengths, finite values,
at least two samples).
"""

from __future__ import annotations

from typing import Any, NamedTuple, Optional, Sequence, Tuple

import numpy as np


class CurveSet(NamedTuple):
    """Curves sampled at increasing wavelengths, as Metamer loads them.

    ``values`` has one row per wavelength and one column per curve, as in
    ``colour.MultiSpectralDistributions.values``.
    """

    name: str
    wavelengths: np.ndarray
    labels: Tuple[str, ...]
    values: np.ndarray

    def to_msds(self):
        """The curves as a ``colour.MultiSpectralDistributions`` (needs colour-science)."""
        colour = _colour()
        return colour.MultiSpectralDistributions(
            self.values, self.wavelengths, name=self.name, labels=list(self.labels)
        )


def _colour():
    try:
        import colour  # noqa: PLC0415 (optional dependency, imported on use)
    except ImportError as e:  # pragma: no cover - exercised only without colour-science
        raise ImportError(
            "this conversion needs colour-science: pip install colour-science"
        ) from e
    return colour


def curve_tuple(obj: Any, what: str) -> Optional[Tuple[str, list, list, list]]:
    """``obj`` as (name, wavelengths, labels, columns) for the extension, or None for a name.

    Accepted: a :class:`CurveSet`; a ``colour.SpectralDistribution`` or
    ``colour.MultiSpectralDistributions`` (anything with ``wavelengths`` and ``values``); a pair
    ``(wavelengths, values)`` with ``values`` of shape (L,) or (L, k).
    """
    if obj is None or isinstance(obj, str):
        return None
    if isinstance(obj, CurveSet):
        name, wavelengths, labels, values = obj
    elif hasattr(obj, "wavelengths") and hasattr(obj, "values"):
        name = str(getattr(obj, "name", what) or what)
        wavelengths, values = obj.wavelengths, obj.values
        labels = getattr(obj, "labels", None)
    elif isinstance(obj, (tuple, list)) and len(obj) == 2:
        name, labels = what, None
        wavelengths, values = obj
    else:
        raise TypeError(
            f"{what}: expected a name, a CurveSet, a colour-science spectral distribution or a "
            f"(wavelengths, values) pair; got {type(obj).__name__}"
        )
    wavelengths = np.asarray(wavelengths, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    if values.ndim == 1:
        values = values[:, None]
    if wavelengths.ndim != 1 or values.ndim != 2 or values.shape[0] != wavelengths.shape[0]:
        raise ValueError(
            f"{what}: {wavelengths.shape[0] if wavelengths.ndim == 1 else wavelengths.shape} "
            f"wavelengths but values of shape {values.shape}: give one row per wavelength"
        )
    if labels is None:
        labels = [f"{i}" for i in range(values.shape[1])]
    labels = [str(label) for label in labels]
    return (str(name), wavelengths.tolist(), labels, values.T.tolist())
