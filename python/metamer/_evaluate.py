"""Spectral images as truth: :func:`read_cube` and :func:`evaluate`, the Python side of
``metamer evaluate`` (the same core computation, the same numbers)."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _metamer
from ._names import call as _call
from ._problem import problem as _problem

METRICS = ("rmse", "mrae", "sam_deg", "de2000", "de2000_second_light")
"""The per-pixel errors, in the order of ``metamer evaluate``'s tables."""


@dataclass
class SpectralImage:
    """A spectral image as read: ``values`` (H, W, L) float32 at ``wavelengths`` (nm),
    ``kind`` ``"reflectance"`` or ``"emission"``, and ``notes`` on what was left out."""

    values: np.ndarray
    wavelengths: np.ndarray
    kind: str
    notes: List[str] = field(default_factory=list)


def read_cube(path: Union[str, os.PathLike], band_wavelengths: Optional[Sequence[float]] = None):
    """Reads a spectral image as ``metamer evaluate --image`` does: a spectral OpenEXR (Fichet et
    al. 2021, as ``colour.io.write_spectral_image_Fichet2021`` writes), an ENVI ``.hdr`` with its
    data, or a folder of single-band images (CAVE's layout; ``band_wavelengths`` for names that
    number the bands).

    >>> import metamer, os
    >>> root = os.environ.get("METAMER_ROOT", ".")
    >>> cube = metamer.read_cube(os.path.join(root, "assets/cubes/ces99.hdr"))
    >>> cube.values.shape, cube.kind
    ((54, 66, 81), 'reflectance')
    """
    nm = None if band_wavelengths is None else [float(v) for v in band_wavelengths]
    raw = _call(_metamer.read_cube, os.fspath(path), band_wavelengths=nm)
    return SpectralImage(
        values=raw["values"],
        wavelengths=np.asarray(raw["wavelengths"], dtype=np.float64),
        kind=raw["kind"],
        notes=list(raw["notes"]),
    )


@dataclass
class MethodScores:
    """One method's scores: ``stats[metric]`` (``mean``, ``median``, ``p95``, ``max``,
    ``undefined``), ``maps[metric]`` (H, W) float32 (NaN where a pixel has no value),
    ``statuses`` (pixels per status) and ``us_per_pixel``."""

    name: str
    stats: Dict[str, Dict[str, float]]
    maps: Dict[str, np.ndarray]
    statuses: Dict[str, int]
    us_per_pixel: float


@dataclass
class Evaluation:
    """What :func:`evaluate` returns: ``methods`` by name (``"paper"`` first), ``wavelengths``
    (the scored grid samples, nm), ``settings`` (the paper's, as the CLI records them),
    ``first_light``, ``second_viewing`` and ``notes``."""

    methods: Dict[str, MethodScores]
    wavelengths: np.ndarray
    settings: Dict[str, Any]
    first_light: str
    second_viewing: str
    notes: List[str]

    def table(self) -> List[Dict[str, Any]]:
        """One row per method: its name, each metric's mean and its µs per pixel."""
        return [
            dict(name=m.name, **{k: m.stats[k]["mean"] for k in METRICS}, us_per_pixel=m.us_per_pixel)
            for m in self.methods.values()
        ]


def evaluate(
    cube: Any,
    wavelengths: Optional[Sequence[float]] = None,
    *,
    kind: Optional[str] = None,
    methods: Union[str, Sequence[str]] = (),
    second_light: str = "f11",
    response: Any = "srgb",
    basis: Any = "response",
    constraints: Union[None, str, Sequence[str]] = None,
    mode: Optional[str] = None,
    rel_eps: Optional[float] = 1e-6,
    eps: Optional[float] = None,
    max_steps: int = 100_000,
    solver: str = "cycle",
    order: str = "cyclic",
    grid: Any = None,
    dual_basis: bool = False,
    fallback: bool = True,
    luminance: str = "auto",
) -> Evaluation:
    """Scores spectral recovery on a spectral image, as ``metamer evaluate`` does: each pixel's
    true spectrum rendered to its colour, recovered by the paper's method (under the settings
    given, the keywords of :func:`metamer.reconstruct`) and by each of ``methods`` (reference
    methods, reflectance cubes only), and compared pixel by pixel: spectral RMSE, MRAE, spectral
    angle (degrees), ΔE00 under the first light and under ``second_light``.

    ``cube`` is an array (H, W, L) with ``wavelengths`` (L values, nm, increasing), a
    :class:`SpectralImage`, or a path :func:`read_cube` reads. ``kind`` defaults to the image's
    own, or ``"reflectance"`` for an array. The defaults of ``mode`` and ``constraints`` follow
    the kind: ``reflectance:d65`` and ``box:0,1`` for a reflectance, ``emission`` and ``nonneg``
    for an emission. Ctrl-C cancels.

    >>> import numpy as np, metamer
    >>> flat = np.full((2, 3, 31), 0.5, dtype=np.float32)          # a grey surface
    >>> e = metamer.evaluate(flat, np.arange(400, 701, 10), grid=(400, 700, 10))
    >>> e.methods["paper"].maps["rmse"].shape, e.methods["paper"].statuses
    ((2, 3), {'converged': 6})
    """
    notes: List[str] = []
    if isinstance(cube, (str, os.PathLike)):
        cube = read_cube(cube)
    if isinstance(cube, SpectralImage):
        notes = list(cube.notes)
        kind = kind or cube.kind
        wavelengths = cube.wavelengths if wavelengths is None else wavelengths
        cube = cube.values
    if wavelengths is None:
        raise TypeError("evaluate: an array needs its band wavelengths (wavelengths=..., nm)")
    kind = kind or "reflectance"
    values = np.asarray(cube)
    if values.ndim != 3:
        raise ValueError(f"evaluate: a cube has shape (height, width, bands), got {values.shape}")
    if np.iscomplexobj(values) or values.dtype.kind not in "uif":
        raise ValueError(f"evaluate: the cube's values are real numbers, got dtype {values.dtype}")
    values = np.require(values.astype(np.float32, copy=False), requirements=("C", "A"))
    if isinstance(methods, str):
        methods = (methods,)
    if constraints is None:
        constraints = ("box:0,1",) if kind == "reflectance" else ("nonneg",)
    if mode is None:
        mode = "reflectance:d65" if kind == "reflectance" else "emission"
    problem = _problem(
        response=response,
        basis=basis,
        constraints=constraints,
        mode=mode,
        rel_eps=rel_eps,
        eps=eps,
        max_steps=max_steps,
        solver=solver,
        order=order,
        wavelengths=grid,
        dual_basis=dual_basis,
        fallback=fallback,
        luminance=luminance,
    )
    raw = _call(
        _metamer.evaluate,
        values,
        [float(v) for v in np.asarray(wavelengths, dtype=np.float64).ravel()],
        kind=str(kind),
        methods=[str(m) for m in methods],
        second_light=str(second_light),
        problem=problem,
    )
    scores = {}
    for m in raw["methods"]:
        scores[m["name"]] = MethodScores(
            name=m["name"],
            stats={k: dict(v) for k, v in m["stats"].items()},
            maps=dict(m["maps"]),
            statuses=dict(m["statuses"]),
            us_per_pixel=m["us_per_pixel"],
        )
    return Evaluation(
        methods=scores,
        wavelengths=np.asarray(raw["wavelengths"]),
        settings=json.loads(raw["settings"]),
        first_light=raw["first_light"],
        second_viewing=raw["second_viewing"],
        notes=notes + list(raw["notes"]),
    )
