"""Metamer from Python: reconstruct light spectra from colours, on numpy arrays.

The functions call Metamer's Rust core, the same code as the ``metamer`` command line and the
explorer: the paper's per-channel cycle with any basis and constraint chain, the exact ``newton``
solver, the reference methods, the envelope of a metamer set, the mismatch table and whole-image
slices.

Example — two surface colours (linear sRGB under D65) back to reflectances in [0, 1]::

    >>> import numpy as np, metamer
    >>> rgb = np.array([[0.18, 0.18, 0.18], [0.6, 0.2, 0.1]])      # linear sRGB
    >>> r = metamer.reconstruct(rgb, mode="reflectance:d65", constraints=("box:0,1",))
    >>> r.status.tolist()
    ['converged', 'converged']
    >>> r.values.shape                                               # 380–780 nm at 5 nm
    (2, 81)
    >>> sds = r.to_sds()            # colour.SpectralDistribution objects (with colour-science)

Errors in the input are ``ValueError`` with the core's one-line message; a row of NaN gets the
status ``invalid`` instead of failing the batch (``invalid="raise"`` to fail it).
"""

from __future__ import annotations

import os
import warnings
from typing import Any, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _metamer
from ._chunks import reconstruct_chunks
from ._curves import CurveSet
from ._evaluate import Evaluation, MethodScores, SpectralImage, evaluate, read_cube
from ._names import call as _call
from ._names import spelled
from ._problem import colours as _colours
from ._problem import grid_arguments
from ._problem import problem as _problem
from ._problem import whole as _whole
from ._results import COLUMNS, Envelope, MethodResult, MismatchRow, Reconstruction, Slices

__all__ = [
    "COLUMNS",
    "CurveSet",
    "Envelope",
    "Evaluation",
    "MethodScores",
    "SpectralImage",
    "MethodResult",
    "MismatchRow",
    "Reconstruction",
    "Slices",
    "builtin",
    "catalogue",
    "envelope",
    "evaluate",
    "method",
    "mismatch",
    "reconstruct",
    "read_cube",
    "reconstruct_chunks",
    "slices",
]

__version__ = _metamer.__version__

Curves = Union[str, CurveSet, Any]
"""A built-in name or CSV path, a :class:`CurveSet`, a colour-science spectral distribution or a
``(wavelengths, values)`` pair."""


def _keep(keep: Optional[Iterable[str]]) -> List[str]:
    """The columns to compute: all by default; ``status`` is always there."""
    if keep is None:
        return list(COLUMNS)
    if isinstance(keep, str):
        keep = (keep,)
    names = [str(k) for k in keep]
    unknown = [k for k in names if k not in COLUMNS and k != "status"]
    if unknown:
        raise ValueError(
            f"keep={tuple(names)!r}: unknown column {unknown[0]!r}; the columns are "
            + ", ".join(("status",) + COLUMNS)
        )
    return [k for k in COLUMNS if k in names]


def _single(dtype: Any) -> bool:
    """Whether ``dtype`` asks for float32 spectra (float64 is the default)."""
    d = np.dtype(dtype)
    if d not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise ValueError(f"dtype={dtype!r}: the spectra are float64 (default) or float32")
    return d == np.dtype(np.float32)


def reconstruct(
    rgb: Any,
    *,
    response: Curves = "srgb",
    basis: Curves = "response",
    constraints: Union[str, Sequence[str]] = ("nonneg",),
    mode: str = "emission",
    illuminant: Curves = None,
    rel_eps: Optional[float] = 1e-6,
    eps: Optional[float] = None,
    max_steps: int = 100_000,
    solver: str = "cycle",
    order: str = "cyclic",
    wavelengths: Any = None,
    rgb_space: str = "target",
    dual_basis: bool = False,
    fallback: bool = True,
    luminance: str = "auto",
    invalid: str = "status",
    keep: Optional[Iterable[str]] = None,
    dtype: Any = np.float64,
) -> Reconstruction:
    """Reconstructs a spectrum for every colour of ``rgb``, in parallel with the GIL released.

    Parameters
    ----------
    rgb
        Colours, shape (..., N): N response values each (``rgb_space="target"``), or linear
        (``"linear-srgb"``) or encoded (``"srgb"``, 0–1) sRGB pixels mapped into the space.
    response, basis
        A built-in name (:func:`catalogue`), a CSV path, or curves as data (a
        ``colour.MultiSpectralDistributions``, a :class:`CurveSet`, or ``(wavelengths, values)``).
        ``basis="response"`` uses the response curves themselves (the paper's choice).
    constraints
        The chain applied after each step, in order: ``none``, ``nonneg``, ``box:LO,HI``,
        ``slope:D``, ``smooth:S``, ``band:LO,HI``.
    mode, illuminant
        ``"emission"`` (spectra are lights), ``"reflectance:NAME"`` (a built-in illuminant or a
        CSV path), or ``"reflectance"`` with ``illuminant=`` a name or curves as data. Data are
        used as they are (their own white on the grid); only the built-in ``d65`` is balanced to
        the sRGB standard's white.
    rel_eps, eps
        Converged when ‖t − achieved‖ ≤ max(eps, rel_eps·‖t‖); each given one must be > 0.
    max_steps, solver, order
        The step cap; ``"cycle"``, ``"cycle-sor"`` or ``"newton"``; ``"cyclic"`` or
        ``"largest-residual"``.
    wavelengths
        The grid: None (380–780 nm at 5 nm), ``(start, end, step)`` in nm, or uniformly spaced
        samples.
    dual_basis, fallback
        Use the basis's biorthogonal dual; finish a stalled cycle by bounded least squares.
    luminance
        Which ȳ sets reflectance mode's scale k = 1/∫I·ȳ, so that white has Y = 1: ``"auto"``
        (an observer's own ȳ — curves labelled ``x_bar, y_bar, z_bar``, as colour-science's
        ``MSDS_CMFS`` are — and the CIE 1931 ȳ for any other set, e.g. a camera), ``"cie1931"``,
        or ``"channel:NAME"`` (a channel of the response, by label or index). For an observer,
        XYZ and ΔE00 are in its own frame, as ``colour.sd_to_XYZ`` computes them.
        ``settings["luminance"]`` records the rule resolved.
    invalid
        ``"status"``: a row that is no target gets the status ``invalid``; ``"raise"``:
        the first such row raises ``ValueError``.
    keep
        The columns to compute, of :data:`COLUMNS` (``"reachability"`` stands for its four);
        the others are None. The status, notes and errors are always there. Default: all.
    dtype
        ``np.float64`` (default) or ``np.float32`` for ``values``: half the memory.

    Rows that repeat another bit for bit (an image's pixels) are solved once, with the very
    answer solving each would give; ``distinct`` says how many were solved. For inputs larger
    than memory see :func:`reconstruct_chunks`.

    Returns
    -------
    Reconstruction
        ``values`` (..., L), ``status``, ``residual``, ``steps`` (...), ``achieved`` (..., N),
        ``wavelengths`` (L) and more; the same numbers ``metamer reconstruct`` prints.

    Example
    -------
    >>> import metamer
    >>> r = metamer.reconstruct([0.2, 0.4, 0.1])        # one colour, S ≥ 0 emission
    >>> str(r.status), r.values.shape
    ('converged', (81,))
    """
    if invalid not in ("status", "raise"):
        raise ValueError(f"invalid={invalid!r}: expected 'status' or 'raise'")
    flat, lead, rgb_space = _colours(rgb, rgb_space)
    problem = _problem(
        response=response,
        basis=basis,
        constraints=constraints,
        mode=mode,
        illuminant=illuminant,
        rel_eps=rel_eps,
        eps=eps,
        max_steps=max_steps,
        solver=solver,
        order=order,
        wavelengths=wavelengths,
        dual_basis=dual_basis,
        fallback=fallback,
        luminance=luminance,
    )
    raw = _call(
        _metamer.reconstruct,
        flat,
        problem=problem,
        rgb_space=rgb_space,
        raise_invalid=invalid == "raise",
        keep=_keep(keep),
        single=_single(dtype),
        lead=list(lead),
    )
    result = Reconstruction._of(raw, lead, problem)
    for note in result.setup_notes:
        if "0–100 scale" in note:
            warnings.warn(note, UserWarning, stacklevel=2)
    return result


def slices(
    image: Any,
    wavelengths: Sequence[float] = (450.0, 550.0, 650.0),
    *,
    rgb_space: str = "srgb",
    stride: int = 1,
    response: Curves = "srgb",
    basis: Curves = "response",
    constraints: Union[str, Sequence[str]] = ("box:0,1",),
    mode: str = "reflectance:d65",
    illuminant: Curves = None,
    rel_eps: Optional[float] = 1e-6,
    eps: Optional[float] = None,
    max_steps: int = 100_000,
    solver: str = "cycle",
    order: str = "cyclic",
    grid: Any = None,
    dual_basis: bool = False,
    fallback: bool = True,
    luminance: str = "auto",
) -> Slices:
    """Monochromatic slices of a whole image at ``wavelengths`` (nm, within the grid), as in the
    paper's Fig. 2 and as ``metamer slices --wavelengths`` makes them: each pixel's
    reconstructed spectrum read at each wavelength, through Metamer's image engine (every distinct
    colour solved once, in parallel; only these wavelengths kept). Ctrl-C cancels.

    ``image`` is a file (PNG, JPEG, TIFF: sRGB-encoded; EXR, HDR: linear — the file says which,
    ``rgb_space`` is for arrays) or pixels of shape (H, W, 3): uint8 or uint16 sRGB codes, or
    floats, sRGB-encoded 0–1 (``rgb_space="srgb"``, the default) or linear (``"linear-srgb"``);
    a NaN pixel is no colour and reads ``invalid``. The defaults read a photo's pixels as
    surfaces under daylight: reflectance under D65 in [0, 1], as ``metamer slices`` does.
    ``stride`` reads every n-th pixel in each direction (a preview). The solve's own grid is
    ``grid=`` (``wavelengths=`` of :func:`reconstruct`).

    >>> import numpy as np, metamer
    >>> s = metamer.slices(np.full((2, 3, 3), 128, dtype=np.uint8), (450, 650))
    >>> s.planes.shape, s.colours, s.counts["converged"]
    ((2, 2, 3), 1, 6)
    """
    stride = _whole(stride, "stride")
    if rgb_space not in ("srgb", "linear-srgb"):
        raise ValueError(f"rgb_space={rgb_space!r}: an image is 'srgb' or 'linear-srgb'")
    if isinstance(image, (str, os.PathLike)):
        file, pixels = os.fspath(image), None
    else:
        file = None
        pixels = np.asarray(image)
        if pixels.dtype.byteorder not in ("=", "|") and pixels.dtype.kind in "uif":
            pixels = pixels.astype(pixels.dtype.newbyteorder("="))  # (a file's big-endian codes)
        if np.iscomplexobj(pixels):
            raise ValueError(f"image pixels: complex values (dtype {pixels.dtype}); pixels are real")
        if pixels.dtype not in (np.uint8, np.uint16):
            pixels = pixels.astype(np.float64)
        pixels = np.require(pixels, requirements=("C", "A"))  # C order, aligned
        if pixels.ndim != 3:
            raise ValueError(f"image pixels: expected shape (height, width, 3), got {pixels.shape}")
    problem = _problem(
        response=response,
        basis=basis,
        constraints=constraints,
        mode=mode,
        illuminant=illuminant,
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
        _metamer.slices,
        [float(w) for w in np.atleast_1d(np.asarray(wavelengths, dtype=np.float64))],
        file=file,
        pixels=pixels,
        encoded=rgb_space == "srgb",
        stride=int(stride),
        problem=problem,
    )
    return Slices._of(raw, problem)


def method(
    name: str, rgb: Any, *, rel_eps: Optional[float] = None, rgb_space: str = "target"
) -> MethodResult:
    """A reference method (``catalogue()["methods"]``) on every colour of ``rgb`` (..., 3), in
    the methods' common frame: reflectance under D65, linear sRGB, 380–780 nm at 5 nm.

    ``rel_eps`` sets an iterative method's tolerance (default 1e-6). A row that is no target
    raises ``ValueError`` naming the row.

    >>> import metamer
    >>> metamer.method("smits1999", [0.5, 0.3, 0.2]).values.shape
    (81,)
    """
    flat, lead, rgb_space = _colours(rgb, rgb_space)
    raw = _call(
        _metamer.method, spelled(name, "method"), flat, rel_eps=rel_eps, rgb_space=rgb_space
    )
    return MethodResult._of(raw, lead)


def envelope(
    rgb: Any,
    *,
    response: Curves = "srgb",
    constraints: Union[str, Sequence[str]] = ("nonneg",),
    mode: str = "emission",
    illuminant: Curves = None,
    wavelengths: Any = None,
    rgb_space: str = "target",
    window_nm: Optional[float] = None,
    luminance: str = "auto",
) -> Union[Envelope, List[Envelope]]:
    """The envelope of the metamer set of a colour: at each wavelength, the lowest and highest
    value any spectrum with this colour under the constraints takes (exact linear programmes).

    ``rgb`` is one colour (N,), which gives one :class:`Envelope`, or a batch (..., N), which
    gives a list of them in flat order, solved in parallel (Ctrl-C stops the batch).
    ``window_nm`` bounds the mean over windows of that width instead of single samples.

    >>> import metamer
    >>> e = metamer.envelope([0.5, 0.5, 0.5], mode="reflectance:d65", constraints="box:0,1")
    >>> e.status, bool((e.lower <= e.upper).all())
    ('solved', True)
    """
    flat, lead, rgb_space = _colours(rgb, rgb_space)
    problem = _problem(
        response=response,
        constraints=constraints,
        mode=mode,
        illuminant=illuminant,
        wavelengths=wavelengths,
        luminance=luminance,
    )
    raws = _call(
        _metamer.envelope, flat, problem=problem, rgb_space=rgb_space, window_nm=window_nm
    )
    envelopes = [Envelope._of(raw, problem) for raw in raws]
    return envelopes[0] if lead == () else envelopes


def mismatch(
    spectra: Any,
    viewings: Sequence[Union[Tuple[str, str], Tuple[str, str, str]]],
    *,
    wavelengths: Any = None,
) -> List[MismatchRow]:
    """The colour of each spectrum (rows of ``spectra``, (n, L)) under each viewing, and its
    CIEDE2000 difference from spectrum 0 under that viewing: metamers under one viewing that part
    under another.

    A viewing is ``(response, mode)`` or ``(label, response, mode)``, e.g.
    ``("srgb", "reflectance:f11")``.

    Two reflectances with the same colour under D65 (the plain cycle's and the smooth preset's)
    part under tungsten light::

    >>> import metamer
    >>> kw = dict(mode="reflectance:d65", constraints="box:0,1")
    >>> a = metamer.reconstruct([0.35, 0.25, 0.15], **kw)
    >>> b = metamer.reconstruct([0.35, 0.25, 0.15], basis="least-slope:40", **kw)
    >>> d65, tungsten = metamer.mismatch(
    ...     [a.values, b.values], [("srgb", "reflectance:d65"), ("srgb", "reflectance:a")])
    >>> bool(d65.delta_e[1] < 1e-3), bool(tungsten.delta_e[1] > 0.1)
    (True, True)
    """
    array = np.require(spectra, dtype=np.float64, requirements=("C", "A"))
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2:
        raise ValueError(f"spectra: expected shape (n, samples), got {array.shape}")
    triples = []
    for v in viewings:
        v = tuple(v)
        if len(v) == 2:
            triples.append((f"{v[0]}, {v[1]}", v[0], v[1]))
        elif len(v) == 3:
            triples.append(v)
        else:
            raise ValueError(f"a viewing is (response, mode) or (label, response, mode); got {v!r}")
    triples = [
        (label, spelled(response, "response"), spelled(mode, "mode"))
        for label, response, mode in triples
    ]
    rows = _call(_metamer.mismatch, array, viewings=triples, **grid_arguments(wavelengths))
    return [MismatchRow(**row) for row in rows]


def catalogue() -> dict:
    """Every built-in name by kind, with a one-line description each (``metamer curves``):
    ``responses``, ``bases``, ``constraints``, ``illuminants``, ``reflectances``, ``solvers``,
    ``methods``, ``orders``, ``rgb_spaces``."""
    return {kind: dict(rows) for kind, rows in _metamer.catalogue().items()}


def builtin(kind: str, name: str) -> CurveSet:
    """A built-in curve set as shipped (``kind``: ``response``, ``illuminant`` or
    ``reflectances``), e.g. ``builtin("reflectances", "colorchecker")``."""
    set_name, wavelengths, labels, columns = _call(
        _metamer.builtin_curves, str(kind).lower(), spelled(name, str(kind).lower())
    )
    return CurveSet(
        set_name, np.asarray(wavelengths), tuple(labels), np.asarray(columns, dtype=np.float64).T
    )
