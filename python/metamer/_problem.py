"""The arguments every function shares, checked and turned into what the extension takes.

A mistake in an argument is a ``ValueError`` (or ``TypeError`` for a wrong kind of object) that
names the keyword, said here before any work starts: ``constraints=None``, ``max_steps=2.5``,
complex colours, a list of three wavelengths that reads as a range.
"""

from __future__ import annotations

import numbers
from typing import Any, Iterable, List, Optional, Tuple, Union

import numpy as np

from ._curves import curve_tuple
from ._names import spelled

# The integer codes an image's pixels come as, and the code of white: such arrays are
# sRGB-encoded pixels (as `metamer.slices` and image files read them).
_CODES = {np.dtype(np.uint8): 255.0, np.dtype(np.uint16): 65535.0}


def colours(rgb: Any, rgb_space: str = "target", what: str = "rgb") -> Tuple[np.ndarray, Tuple[int, ...], str]:
    """``rgb`` (..., N) as a C-contiguous (n, N) float64 array, its leading shape, and the space
    its numbers are in.

    uint8 and uint16 arrays are 8- and 16-bit sRGB codes (0–255, 0–65535), as image files and
    :func:`metamer.slices` read them: they are scaled to 0–1 and read as encoded sRGB, and they
    are refused beside another ``rgb_space`` (codes are no targets). Complex and non-numeric
    arrays are refused.
    """
    if (
        type(rgb) is np.ndarray
        and rgb.dtype == np.float64
        and rgb.ndim > 0
        and rgb.flags.c_contiguous
        and rgb.flags.aligned
    ):
        # (The common case, checked first: a loop over single colours pays for every test.)
        return rgb.reshape(-1, rgb.shape[-1]), rgb.shape[:-1], rgb_space
    array = np.asarray(rgb)
    if array.dtype.byteorder not in ("=", "|") and array.dtype.kind in "uif":
        # (A file's big-endian numbers, e.g. 16-bit codes: the same values in this machine's order.)
        array = array.astype(array.dtype.newbyteorder("="))
    if array.dtype in _CODES:
        if rgb_space not in ("srgb", "target"):
            raise ValueError(
                f"{what}: a {array.dtype} array holds sRGB codes (0–{_CODES[array.dtype]:.0f}); "
                f"they are encoded sRGB, not rgb_space={rgb_space!r}: give rgb_space='srgb' or floats"
            )
        if rgb_space == "target":
            raise ValueError(
                f"{what}: a {array.dtype} array holds sRGB codes (0–{_CODES[array.dtype]:.0f}), "
                "not targets in the response space: give rgb_space='srgb' to read them as pixels"
            )
        array = array.astype(np.float64) / _CODES[array.dtype]
    elif np.iscomplexobj(array):
        raise ValueError(f"{what}: complex values (dtype {array.dtype}); a colour's numbers are real")
    elif array.dtype.kind not in "biuf":
        try:
            array = array.astype(np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{what}: expected numbers, got an array of {array.dtype} ({e})") from None
    array = np.asarray(array, dtype=np.float64)
    if array.ndim == 0:
        raise ValueError(f"{what}: expected an array of shape (..., channels), got a scalar")
    lead = array.shape[:-1]
    # C order and aligned: an array unpickled from another process (a Dask worker's block) may
    # lie at an odd address, and the extension reads it in place.
    flat = np.require(array.reshape(-1, array.shape[-1]), requirements=("C", "A"))
    return flat, lead, rgb_space


def whole(value: Any, what: str, least: int = 1) -> int:
    """``value`` as an int of at least ``least``; a fraction, a bool or a non-number refused."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{what} must be a whole number, got {value!r}")
    if not float(value).is_integer():
        raise ValueError(f"{what} must be a whole number, got {value!r}")
    if int(value) < least:
        raise ValueError(f"{what} must be at least {least}, got {value!r}")
    return int(value)


def mode_of(mode: str, illuminant: Optional[str]) -> str:
    """The mode spelling. An illuminant (its name, or the label of its data) goes with
    ``mode="reflectance"`` and names the light there: it is refused beside ``"emission"``
    (nothing lights a light) and beside ``"reflectance:NAME"`` (two illuminants). Plain
    ``"reflectance"`` is lit by D65, and says so: ``"reflectance:d65"``."""
    if not isinstance(mode, str):
        raise TypeError(f"mode must be a string ('emission', 'reflectance:d65', …), got {mode!r}")
    mode = spelled(mode, "mode")
    if illuminant is None:
        return "reflectance:d65" if mode == "reflectance" else mode
    if mode != "reflectance":
        raise ValueError(
            f"illuminant= goes with mode='reflectance' (got mode={mode!r}): in emission mode the "
            "spectra are lights, and 'reflectance:NAME' names an illuminant already"
        )
    return f"reflectance:{illuminant}"


def constraint_list(constraints: Union[str, Iterable[str]]) -> List[str]:
    """The constraint chain as a list of specs."""
    if isinstance(constraints, str):
        return [spelled(constraints, "constraint")]
    if constraints is None or not isinstance(constraints, Iterable):
        raise TypeError(
            f"constraints={constraints!r}: give a constraint ('nonneg', 'box:0,1', or 'none' for "
            "no constraint) or a sequence of them"
        )
    out = []
    for c in constraints:
        if not isinstance(c, str):
            raise TypeError(f"constraints: each is a string such as 'nonneg'; got {c!r}")
        out.append(spelled(c, "constraint"))
    return out


def grid_arguments(wavelengths: Any) -> dict:
    """The grid keyword for the extension: None (the default 380–780 nm at 5 nm), a range
    ``(start, end, step)`` in nm (a tuple, or a ``colour.SpectralShape``; end included, the core
    checks that the steps fit), or uniformly spaced wavelengths (a list or an array)."""
    if wavelengths is None:
        return {"wavelengths": None, "grid_range": None}
    if all(hasattr(wavelengths, a) for a in ("start", "end", "interval")):
        # colour.SpectralShape(start, end, interval)
        shape = (wavelengths.start, wavelengths.end, wavelengths.interval)
        return {"wavelengths": None, "grid_range": tuple(float(v) for v in shape)}
    if isinstance(wavelengths, tuple) and len(wavelengths) == 3:
        return {"wavelengths": None, "grid_range": tuple(float(v) for v in wavelengths)}
    samples = np.asarray(wavelengths, dtype=np.float64)
    if samples.ndim != 1:
        raise ValueError(f"wavelengths: expected one dimension, got shape {samples.shape}")
    if samples.size == 3 and not np.allclose(np.diff(samples), samples[1] - samples[0]):
        raise ValueError(
            f"wavelengths={list(wavelengths)!r}: a list or array is the samples themselves, and "
            "these are not uniformly spaced; for a range give a tuple (start, end, step) or "
            "colour.SpectralShape(start, end, step)"
        )
    return {"wavelengths": samples.tolist(), "grid_range": None}


# Problems already built, by their arguments: a loop over colours in a notebook asks for the
# same one each call. Only arguments that are plain values (names, numbers, tuples of them) are
# remembered: an array or a colour-science object may change between calls.
_BUILT: dict = {}
_PLAIN = (str, int, float, bool, type(None))


def _simple(value: Any) -> bool:
    """A name, a number, None, or a tuple of names (a constraint chain)."""
    return type(value) in _PLAIN or (type(value) is tuple and all(type(c) is str for c in value))


def _frozen(value: Any) -> Any:
    """``value`` as a hashable key, or a TypeError when it is not a plain value."""
    if isinstance(value, _PLAIN):
        return (type(value), value)
    if isinstance(value, (tuple, list)):
        return (type(value), tuple(_frozen(v) for v in value))
    raise TypeError("not a plain value")


def problem(**arguments: Any) -> dict:
    """The problem's keywords (those of :func:`build`) as the dict every binding takes, built
    once per distinct set of plain arguments. The dict is shared: the bindings only read it."""
    if all(_simple(v) for v in arguments.values()):
        # (The common case: names and numbers only. The keywords come in one order per caller,
        # and a key in another order is only a second entry; the types are part of the key, so
        # True is not taken for 1.)
        key = tuple((k, type(v), v) for k, v in arguments.items())
    else:
        try:
            key = tuple(sorted((k, _frozen(v)) for k, v in arguments.items()))
        except TypeError:
            return build(**arguments)
    built = _BUILT.get(key)
    if built is None:
        if len(_BUILT) >= 64:
            _BUILT.clear()
        built = _BUILT[key] = build(**arguments)
    return built


def build(
    *,
    response: Any = "srgb",
    basis: Any = "response",
    constraints: Union[str, Iterable[str]] = ("nonneg",),
    mode: str = "emission",
    illuminant: Any = None,
    rel_eps: Optional[float] = 1e-6,
    eps: Optional[float] = None,
    max_steps: Any = 100_000,
    solver: str = "cycle",
    order: str = "cyclic",
    wavelengths: Any = None,
    dual_basis: bool = False,
    fallback: bool = True,
    luminance: str = "auto",
) -> dict:
    """The problem's keywords as the dict every binding takes (the CLI's flags, by name)."""
    steps = whole(max_steps, "max_steps")
    for what, value in (("rel_eps", rel_eps), ("eps", eps)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, numbers.Real)):
            raise TypeError(f"{what} must be a number or None, got {value!r}")
    for what, value in (("solver", solver), ("order", order), ("luminance", luminance)):
        if not isinstance(value, str):
            raise TypeError(f"{what} must be a string, got {value!r}")
    # Each curve argument converted once: the data (None for a name) and the name it goes by.
    given = {
        what: (curve_tuple(obj, what), spelled(obj, what))
        for what, obj in (("response", response), ("basis", basis), ("illuminant", illuminant))
    }
    name = {what: tup[0] if tup else obj for what, (tup, obj) in given.items()}
    return dict(
        response=name["response"],
        basis=name["basis"],
        constraints=constraint_list(constraints),
        mode=mode_of(mode, name["illuminant"]),
        eps=None if eps is None else float(eps),
        rel_eps=None if rel_eps is None else float(rel_eps),
        max_steps=steps,
        order=spelled(order, "order"),
        solver=spelled(solver, "solver"),
        dual_basis=bool(dual_basis),
        fallback=bool(fallback),
        luminance=spelled(luminance, "luminance"),
        response_curves=given["response"][0],
        basis_curves=given["basis"][0],
        illuminant_curves=given["illuminant"][0],
        **grid_arguments(wavelengths),
    )
