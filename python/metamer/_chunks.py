"""Batches larger than memory: :func:`reconstruct_chunks` solves a batch a chunk of rows at a
time, reading each chunk from its source as it goes (a ``.npy`` file is opened memory-mapped,
so only the chunk being solved is read), and hands each result over before the next is read.

Each chunk is an ordinary :func:`metamer.reconstruct` call, so its rows get the same answers as
in one call over the whole batch (a colour's solve depends on its numbers alone), repeated
colours within the chunk are solved once, and ``keep=`` / ``dtype=`` bound what each chunk's
result holds.
"""

from __future__ import annotations

import os
from typing import Any, Iterator, NamedTuple

import numpy as np

from ._problem import whole


class Chunk(NamedTuple):
    """One chunk of a batch and its result."""

    start: int
    """The chunk's first row in the batch (along the first axis)."""
    stop: int
    """One past its last row."""
    result: Any
    """Its :class:`metamer.Reconstruction`, shaped like ``source[start:stop]``."""


def _source(source: Any) -> np.ndarray:
    """``source`` as an array that reads only what is indexed: a ``.npy`` path memory-mapped,
    an array (``np.memmap`` included) as it is."""
    if isinstance(source, (str, os.PathLike)):
        path = os.fspath(source)
        if not path.endswith(".npy"):
            raise ValueError(f"{path}: reconstruct_chunks reads a .npy file (or an array)")
        try:
            array = np.load(path, mmap_mode="r")
        except (OSError, ValueError) as e:
            raise ValueError(f"{path}: not a readable .npy file ({e})") from None
    else:
        array = source if isinstance(source, np.ndarray) else np.asarray(source)
    if array.ndim < 2:
        raise ValueError(
            f"reconstruct_chunks: expected a batch of colours, shape (rows, ..., N); got {array.shape}"
        )
    return array


def reconstruct_chunks(source: Any, *, chunk_rows: int = 65_536, **kwargs: Any) -> Iterator[Chunk]:
    """Reconstructs the colours of ``source`` a chunk of rows at a time, yielding a
    :class:`Chunk` (``start``, ``stop``, ``result``) for each.

    ``source`` is a ``.npy`` file (opened memory-mapped) or an array of shape (rows, ..., N),
    such as an ``np.memmap``; ``chunk_rows`` rows of its first axis are read and solved at a time.
    Every keyword of :func:`metamer.reconstruct` applies to each chunk: with ``keep=`` and
    ``dtype=np.float32`` a chunk of 65 536 colours holds about 21 MB of spectra.

    Write each chunk where it belongs, e.g. into a memory-mapped ``.npy`` of the results::

    >>> import numpy as np, metamer
    >>> rgb = np.random.default_rng(0).uniform(0.05, 0.9, (1000, 3))
    >>> out = np.empty((1000, 81), dtype=np.float32)
    >>> for c in metamer.reconstruct_chunks(rgb, chunk_rows=256, keep=("values",), dtype=np.float32):
    ...     out[c.start:c.stop] = c.result.values
    >>> bool(np.array_equal(out, metamer.reconstruct(rgb, dtype=np.float32).values))
    True
    """
    from . import reconstruct  # noqa: PLC0415 (the package imports this module)

    rows = whole(chunk_rows, "chunk_rows")
    array = _source(source)
    for start in range(0, array.shape[0], rows):
        stop = min(start + rows, array.shape[0])
        yield Chunk(start, stop, reconstruct(np.asarray(array[start:stop]), **kwargs))
