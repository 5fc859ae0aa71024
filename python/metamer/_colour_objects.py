"""Results as colour-science objects, built fast enough for real batches.

colour-science builds every column of a ``MultiSpectralDistributions`` (and every
``SpectralDistribution``) through its validating constructor, about 0.3 ms each: 10 000 spectra
took 3.4 s. The spectra here share one grid and one dtype, so one object is built by the
constructor and the others are copies of it that differ only in their values and names (each a
copy of its own row, with the template's interpolator settings and its own callbacks). The copy
is checked against what the constructor would give (the template's type and attributes); where a
colour-science release lays its objects out otherwise, the constructor builds each as before.
"""

from __future__ import annotations

import copy
from typing import List, Sequence

import numpy as np

from ._curves import _colour

# What a copy replaces of its template's attributes (colour.continuous.Signal, 0.4.x): its
# values and names, its continuous function (built on first use), and its own copies of every
# mutable attribute (the interpolator's and extrapolator's settings, the callbacks' lists).
_OWN = (
    "_range",
    "_name",
    "_display_name",
    "_function",
    "_callbacks",
    "_interpolator_kwargs",
    "_extrapolator_kwargs",
)


def _copies_of(template, rows: np.ndarray, names: Sequence[str]) -> List:
    """Copies of the signal ``template`` with each row of ``rows`` as its values."""
    own = template.__dict__
    if not all(k in own for k in _OWN):
        raise LookupError("colour-science lays out its signals otherwise")
    out = []
    cls = type(template)
    callbacks = own["_callbacks"]
    interpolator, extrapolator = own["_interpolator_kwargs"], own["_extrapolator_kwargs"]
    for row, name in zip(rows, names):
        sd = object.__new__(cls)
        d = sd.__dict__
        d.update(own)
        own_callbacks = copy.copy(callbacks)  # (the same mapping type, e.g. a defaultdict)
        for key, listed in callbacks.items():
            own_callbacks[key] = list(listed)
        d["_callbacks"] = own_callbacks
        d["_interpolator_kwargs"] = dict(interpolator)
        d["_extrapolator_kwargs"] = dict(extrapolator)
        d["_range"] = np.array(row, dtype=template.dtype)
        d["_name"] = d["_display_name"] = name
        d["_function"] = None  # (its continuous function is built on first use, from its values)
        out.append(sd)
    return out


def sds(values: np.ndarray, wavelengths: np.ndarray, names: List[str]) -> List:
    """A ``colour.SpectralDistribution`` per row of ``values`` (..., L)."""
    colour = _colour()
    flat = values.reshape(-1, values.shape[-1])
    if flat.shape[0] == 0:
        return []
    first = colour.SpectralDistribution(flat[0], wavelengths, name=names[0])
    try:
        return [first] + _copies_of(first, flat[1:], names[1:])
    except LookupError:
        return [first] + [
            colour.SpectralDistribution(row, wavelengths, name=name)
            for row, name in zip(flat[1:], names[1:])
        ]


def msds(values: np.ndarray, wavelengths: np.ndarray, name: str, labels: List[str]):
    """One ``colour.MultiSpectralDistributions``, a column per row of ``values`` (..., L)."""
    colour = _colour()
    flat = values.reshape(-1, values.shape[-1])
    if flat.shape[0] < 2:
        return colour.MultiSpectralDistributions(flat.T, wavelengths, name=name, labels=labels)
    out = colour.MultiSpectralDistributions(flat[:1].T, wavelengths, name=name, labels=labels[:1])
    d = out.__dict__
    try:
        if "_signals" not in d or "_display_labels" not in d:
            raise LookupError("colour-science lays out its distributions otherwise")
        template = out.signals[labels[0]]
        d["_signals"] = dict(zip(labels, [template] + _copies_of(template, flat[1:], labels[1:])))
        d["_display_labels"] = list(labels)
        return out
    except LookupError:
        return colour.MultiSpectralDistributions(flat.T, wavelengths, name=name, labels=labels)
