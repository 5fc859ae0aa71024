"""What Metamer's functions return: arrays shaped like the input, with their names.

Each result keeps the leading shape of the colours it was given: ``rgb`` of shape (..., N) gives
``values`` of shape (..., L), ``status`` of shape (...), and so on. A single colour (shape (N,))
gives scalars and a one-dimensional spectrum.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

from . import _colour_objects, _metamer
from ._names import python_words


def _shaped(array: np.ndarray, lead: Tuple[int, ...]) -> np.ndarray:
    """``array`` (n, ...) with its first axis unflattened to ``lead``."""
    return array.reshape(lead + array.shape[1:])


# Every column `reconstruct` can compute, by the names `keep=` takes, in the order of
# Reconstruction's fields; "reachability" stands for its four columns.
COLUMNS = (
    "values",
    "target",
    "achieved",
    "residual",
    "relative_residual",
    "steps",
    "elapsed_s",
    "spectrum_from",
    "reachability",
)
_REACHABILITY = (
    "reachability_decided",
    "nearest_reachable",
    "distance_to_reachable",
    "distance_lower_bound",
)
# The numeric columns as the extension returns them, shaped like the colours (`spectrum_from`
# comes as codes, decoded apart).
_ARRAYS = tuple(c for c in COLUMNS if c not in ("spectrum_from", "reachability")) + _REACHABILITY


# The extension's tables of names (fixed: the status codes and the finish codes), as arrays.
_TABLES: Dict[Tuple[str, ...], np.ndarray] = {}


def _decoded(coded) -> np.ndarray:
    """An array of str from (uint8 codes, the names they index)."""
    codes, names = coded
    key = tuple(names)
    table = _TABLES.get(key)
    if table is None:
        table = _TABLES[key] = np.asarray(names if names else ("",), dtype=str)
    return table[codes]


def _settings(text: str, problem: dict) -> dict:
    """The settings as the CLI prints them, and which curves were given as data (then the names
    in the settings only label them, and replaying the settings by name would solve another
    problem)."""
    settings = json.loads(text)
    settings["curves_given_as_data"] = [
        k for k in ("response", "basis", "illuminant") if problem.get(f"{k}_curves") is not None
    ]
    return settings


@dataclass(frozen=True)
class Reconstruction:
    """Spectra reconstructed by :func:`metamer.reconstruct`, one per colour.

    ``status`` is one of ``converged``, ``step_cap``, ``stalled``, ``diverged``,
    ``infeasible`` (as ``metamer reconstruct`` prints it), or ``invalid`` for a row whose
    numbers are no target (NaN, infinite): that row's spectrum and numbers are NaN and
    ``errors`` says why. ``converged`` only when the residual recomputed from the returned
    spectrum is within the tolerance.
    """

    values: Optional[np.ndarray]
    """The spectra, (..., L)."""
    wavelengths: np.ndarray
    """The grid, nm (L)."""
    target: Optional[np.ndarray]
    """The colours solved for, in the response space (..., N)."""
    achieved: Optional[np.ndarray]
    """The colour of each returned spectrum, recomputed (..., N)."""
    residual: Optional[np.ndarray]
    """‖target − achieved‖ (...)."""
    relative_residual: Optional[np.ndarray]
    """‖target − achieved‖ / ‖target‖ (...; the residual itself for black)."""
    steps: Optional[np.ndarray]
    """Correction steps taken (..., int64; one step corrects one channel)."""
    status: np.ndarray
    """How each solve ended (..., str)."""
    spectrum_from: Optional[np.ndarray]
    """``solver``, ``least_change`` (a stalled cycle's spectrum moved as little as reaching the
    colour needs), ``exact_fallback`` (bounded least squares, where that did not finish) or
    ``nearest_reachable`` (..., str)."""
    reachability_decided: Optional[np.ndarray]
    """Whether reachability was decided (...; a run under bounds that did not converge)."""
    nearest_reachable: Optional[np.ndarray]
    """The nearest colour the constraint allows (..., N; NaN where not decided)."""
    distance_to_reachable: Optional[np.ndarray]
    """‖target − nearest reachable‖ (...; NaN where not decided)."""
    distance_lower_bound: Optional[np.ndarray]
    """A proven lower bound on that distance: ``infeasible`` only when it exceeds the tolerance
    (...; NaN where not decided)."""
    elapsed_s: Optional[np.ndarray]
    """Solve time per colour, s (...)."""
    notes: Dict[int, List[str]] = field(repr=False)
    """Flat row index → what that row's user should know beyond its status (rows with notes)."""
    setup_notes: List[str] = field(repr=False)
    """What to know about how the settings were read (e.g. curves resampled onto the grid)."""
    errors: Dict[int, str] = field(repr=False)
    """Flat row index → why that row is ``invalid``."""
    _settings_json: str = field(repr=False)
    """The settings as the extension wrote them (read into :attr:`settings` on first use)."""
    distinct: int = field(repr=False)
    """Distinct colours solved: rows that repeat another bit for bit share its one solve (and
    its ``elapsed_s``), with the very answer solving each gives."""
    _problem: dict = field(repr=False, compare=False)
    """The problem it was solved for (its response space gives :attr:`de2000` on first use)."""

    @functools.cached_property
    def settings(self) -> Dict[str, object]:
        """The settings, as ``metamer reconstruct`` prints them, and ``curves_given_as_data``:
        which of response, basis and illuminant were given as data (their names then only label
        them)."""
        return _settings(self._settings_json, self._problem)

    @functools.cached_property
    def de2000(self) -> np.ndarray:
        """CIEDE2000 between target and achieved (...), in the space's CIELAB, as ``metamer
        reconstruct``'s ``de2000``; computed on first use (it costs as much as a few steps of
        the solve). NaN for invalid rows; ``ValueError`` unless the space has three channels."""
        if self.target is None or self.achieved is None:
            raise ValueError("de2000 needs the target and achieved columns: keep them (keep=)")
        flat = lambda a: np.require(a.reshape(-1, a.shape[-1]), requirements=("C", "A"))  # noqa: E731
        de = _metamer.delta_e(flat(self.target), flat(self.achieved), problem=self._problem)
        return de.reshape(self.shape)

    @classmethod
    def _of(cls, raw: dict, lead: Tuple[int, ...], problem: dict) -> "Reconstruction":
        # (The extension gives every column in the colours' leading shape already.)
        fields = {k: raw.get(k) for k in _ARRAYS}
        fields["status"] = _decoded(raw["status"])
        fields["spectrum_from"] = (
            _decoded(raw["spectrum_from"]) if "spectrum_from" in raw else None
        )
        # (Rows that repeat a colour share its notes' strings: each distinct text is reworded once.)
        worded: Dict[str, str] = {}

        def words(text: str) -> str:
            out = worded.get(text)
            if out is None:
                out = worded[text] = python_words(text)
            return out

        fields.update(
            wavelengths=raw["wavelengths"],
            notes={i: [words(t) for t in n] for i, n in raw["notes"].items()},
            setup_notes=[words(t) for t in raw["setup_notes"]],
            errors={i: python_words(m) for i, m in raw["errors"].items()},
            distinct=int(raw["distinct"]),
            _settings_json=raw["settings"],
            _problem=problem,
        )
        # Every field set at once, as the generated __init__ would set them one by one (through
        # the frozen class's object.__setattr__, which a loop over single colours pays for).
        result = cls.__new__(cls)
        result.__dict__.update(fields)
        return result

    @property
    def shape(self) -> Tuple[int, ...]:
        """The leading shape of the colours (``()`` for one colour)."""
        return self.status.shape

    @property
    def converged(self) -> np.ndarray:
        """True where the status is ``converged`` (...)."""
        return self.status == "converged"

    @property
    def counts(self) -> Dict[str, int]:
        """Colours by status, e.g. ``{"converged": 22, "infeasible": 2}`` (statuses present only)."""
        names, n = np.unique(self.status.reshape(-1), return_counts=True)
        return {str(k): int(v) for k, v in zip(names, n)}

    def _spectra(self) -> np.ndarray:
        if self.values is None:
            raise ValueError("the spectra were not kept (keep= without 'values')")
        return self.values

    def to_sds(self) -> list:
        """The spectra as a flat list of ``colour.SpectralDistribution`` (needs colour-science),
        each named ``metamer I: STATUS``."""
        names = [f"metamer {i}: {s}" for i, s in enumerate(self.status.reshape(-1))]
        return _colour_objects.sds(self._spectra(), self.wavelengths, names)

    def to_msds(self):
        """The spectra as one ``colour.MultiSpectralDistributions``, a column per colour
        labelled by its flat index (needs colour-science)."""
        values = self._spectra()
        labels = [str(i) for i in range(int(np.prod(self.shape)))]
        return _colour_objects.msds(values, self.wavelengths, "metamer reconstruct", labels)

    def __repr__(self) -> str:
        counts = ", ".join(f"{k}: {v}" for k, v in sorted(self.counts.items()))
        return (
            f"Reconstruction(shape={self.shape}, samples={self.wavelengths.size} "
            f"({self.wavelengths[0]:g}–{self.wavelengths[-1]:g} nm), {counts or 'empty'})"
        )


@dataclass(frozen=True)
class MethodResult:
    """Reflectances recovered by a reference method (:func:`metamer.method`), in the methods'
    common frame: reflectance under D65, linear sRGB, 380–780 nm at 5 nm."""

    method: str
    """The method's name."""
    settings: str
    """Its parameters, as ``metamer reconstruct --method`` prints them."""
    values: np.ndarray
    """The reflectances (..., L); a method may leave [0, 1] where it allows."""
    wavelengths: np.ndarray
    """The grid, nm (L)."""
    target: np.ndarray
    """The colours (..., 3)."""
    achieved: np.ndarray
    """The colour of each reflectance, recomputed (..., 3)."""
    residual: np.ndarray
    """‖target − achieved‖ (...)."""
    de2000: np.ndarray
    """CIEDE2000 between target and achieved (...)."""
    iterations: np.ndarray
    """Iterations taken (...; 0 for a closed-form method)."""
    converged: np.ndarray
    """Whether the method met its accuracy (...; closed forms always do what they do)."""
    elapsed_s: np.ndarray
    """Time per colour, s (...)."""

    @classmethod
    def _of(cls, raw: dict, lead: Tuple[int, ...]) -> "MethodResult":
        keys = ("values", "target", "achieved", "residual", "de2000", "iterations", "converged",
                "elapsed_s")
        return cls(
            method=raw["method"],
            settings=raw["settings"],
            wavelengths=np.asarray(raw["wavelengths"]),
            **{k: _shaped(raw[k], lead) for k in keys},
        )

    def to_sds(self) -> list:
        """The reflectances as a flat list of ``colour.SpectralDistribution``."""
        n = int(np.prod(self.converged.shape))
        names = [f"{self.method} {i}" for i in range(n)]
        return _colour_objects.sds(self.values, self.wavelengths, names)

    def to_msds(self):
        """The reflectances as one ``colour.MultiSpectralDistributions``, a column per colour
        labelled by its flat index."""
        labels = [str(i) for i in range(int(np.prod(self.converged.shape)))]
        return _colour_objects.msds(self.values, self.wavelengths, self.method, labels)


@dataclass(frozen=True)
class Envelope:
    """The envelope of a metamer set (:func:`metamer.envelope`): at each wavelength the lowest and
    highest value that any spectrum with the colour under the constraints takes."""

    status: str
    """``solved``, ``unbounded`` (some bound is infinite) or ``infeasible`` (no spectrum)."""
    lower: Optional[np.ndarray]
    """The lowest value per wavelength (L; −inf where unbounded; None when infeasible)."""
    upper: Optional[np.ndarray]
    """The highest value per wavelength (L; +inf where unbounded; None when infeasible)."""
    lowest: Optional[np.ndarray]
    """For each bound, a spectrum with the colour that attains ``lower`` there (one row per
    bound × L; NaN rows where unbounded; None when infeasible): a metamer at the edge of the set."""
    highest: Optional[np.ndarray]
    """The same for ``upper``."""
    reason: Optional[str]
    """Why there are no bounds, when infeasible."""
    wavelengths: np.ndarray
    """The grid (or the window centres), nm."""
    target: np.ndarray
    """The colour, in the response space."""
    window_nm: Optional[float]
    """The window each bound is a mean over, nm (None: single samples)."""
    samples_at_constraint_limits: Optional[int]
    """How many samples' bounds are the constraint's own limits."""
    programmes_at_reduced_accuracy: int
    """Linear programmes solved only at the reduced accuracy."""
    elapsed_s: float
    """Time for all programmes, s."""
    settings: Dict[str, object] = field(repr=False)
    """What defines the set: response, constraints, mode, grid."""

    @classmethod
    def _of(cls, raw: dict, problem: dict) -> "Envelope":
        raw = dict(raw)
        raw["settings"] = _settings(raw["settings"], problem)
        return cls(**raw)


@dataclass(frozen=True)
class MismatchRow:
    """The colours of some spectra under one viewing (:func:`metamer.mismatch`)."""

    label: str
    """What the viewing is called."""
    response: str
    """Its response set."""
    mode: str
    """Its mode (``emission`` or ``reflectance:ILLUMINANT``)."""
    xyz: np.ndarray
    """What the response set reports, in XYZ (n, 3)."""
    lab: np.ndarray
    """CIELAB against the viewing's white (n, 3)."""
    srgb8: np.ndarray
    """The display colour, sRGB-encoded 8-bit after clipping (n, 3, uint8)."""
    clipped: np.ndarray
    """Whether the colour lay outside the sRGB gamut before clipping (n)."""
    delta_e: np.ndarray
    """CIEDE2000 from spectrum 0 under this viewing (n)."""


@dataclass(frozen=True)
class Slices:
    """Monochromatic slices of an image (:func:`metamer.slices`), as in the paper's Fig. 2: the
    reconstructed spectra read at some wavelengths, S(x, y, λ)."""

    planes: np.ndarray
    """One plane per wavelength (k, H′, W′; float32); NaN where a pixel is no colour."""
    wavelengths: Tuple[float, ...]
    """The wavelengths, nm."""
    peak: float
    """The largest finite value over all planes."""
    white: float
    """The 99th percentile of the finite values: a display scale a few extreme pixels do not set."""
    colours: int
    """Distinct colours solved (each once)."""
    stride: int
    """1 at full resolution; n when every n-th pixel in each direction was read."""
    counts: Dict[str, int]
    """Pixels by status (``exact_fallback`` and ``nearest_reachable`` are among the converged and
    the infeasible)."""
    settings: Dict[str, object] = field(repr=False)
    """The settings the image was solved with."""

    @classmethod
    def _of(cls, raw: dict, problem: dict) -> "Slices":
        raw = dict(raw)
        raw["settings"] = _settings(raw["settings"], problem)
        raw["wavelengths"] = tuple(raw["wavelengths"])
        return cls(**raw)
