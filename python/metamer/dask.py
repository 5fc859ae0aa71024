"""Metamer over Dask: batches and images larger than one machine's memory, on a cluster.

``metamer.dask.reconstruct(x)`` takes a ``dask.array`` of colours (..., N), chunked along its
leading axes (rows of a table, tiles of an image), and gives ``dask.array`` results of the same
chunks: each block is one :func:`metamer.reconstruct` call on the worker that holds it, with the
repeated colours of the block solved once and the GIL released (so threads in one worker run
blocks side by side). Nothing here distributes work: Dask schedules the blocks, on threads, on a
local cluster or on whatever ``dask.distributed.Client`` is active.

    >>> import dask.array as da, numpy as np, metamer, metamer.dask
    >>> rgb = da.from_array(np.random.default_rng(0).uniform(0.05, 0.9, (1000, 3)), chunks=(250, 3))
    >>> r = metamer.dask.reconstruct(rgb, keep=("values", "status"), dtype=np.float32)
    >>> values, status = da.compute(r["values"], r["status"])       # one solve per block
    >>> values.shape, metamer.dask.counts(r["status"])
    ((1000, 81), {'converged': 1000})

Compute the results together (``dask.compute(*r.values())``) or store them together
(``da.store``): each result reads its block's one solve, so computing them one at a time
solves every block once per result.
"""

from __future__ import annotations

from typing import Any, Dict, Iterable, Optional

import numpy as np

import metamer

# The status names as one fixed-width string type, so that every block's array has the same
# dtype (the longest name, `nearest_reachable`, has 17 characters).
_NAMES = np.dtype("U17")


def _columns(r: "metamer.Reconstruction") -> Dict[str, np.ndarray]:
    """The array columns a result kept, the names as fixed-width strings."""
    out = {}
    for name in r.__dataclass_fields__:
        value = getattr(r, name)
        if isinstance(value, np.ndarray) and name != "wavelengths":
            out[name] = value.astype(_NAMES) if value.dtype.kind == "U" else value
    return out


def _solve(block: np.ndarray, kwargs: dict) -> Dict[str, np.ndarray]:
    """One block's columns (runs on a worker)."""
    return _columns(metamer.reconstruct(block, **kwargs))


def reconstruct(
    rgb: Any, *, keep: Optional[Iterable[str]] = ("values", "status"), **kwargs: Any
) -> Dict[str, Any]:
    """:func:`metamer.reconstruct` over every block of the dask array ``rgb`` (..., N).

    ``rgb`` is rechunked to one chunk along its last axis (a colour's numbers together) and kept
    as chunked along the others. Every keyword of :func:`metamer.reconstruct` applies; ``keep``
    (default: the spectra and the status) says which columns become results, and
    ``dtype=np.float32`` halves the spectra. Returns a dict: column name → ``dask.array`` shaped
    like the in-memory result (``values`` (..., L), ``status`` (...), ...), lazily computed.
    """
    import dask  # noqa: PLC0415 (optional dependency, imported on use)
    import dask.array as da  # noqa: PLC0415

    if not isinstance(rgb, da.Array):
        raise TypeError(f"metamer.dask.reconstruct takes a dask.array; got {type(rgb).__name__}")
    if rgb.ndim < 2:
        raise ValueError(f"rgb: expected colours of shape (..., N) with N last; got {rgb.shape}")
    kwargs = dict(kwargs, keep=tuple(keep) if keep is not None else None)
    # The columns and their shapes from one black colour solved here (which also checks the
    # arguments before any worker sees them).
    probe = _columns(metamer.reconstruct(np.zeros((1, rgb.shape[-1]), dtype=rgb.dtype), **kwargs))
    rgb = rgb.rechunk({rgb.ndim - 1: -1})
    blocks = rgb.to_delayed()[..., 0]
    solved = np.empty(blocks.shape, dtype=object)
    for index in np.ndindex(blocks.shape):
        solved[index] = dask.delayed(_solve, pure=True)(blocks[index], kwargs)
    out = {}
    for name, column in probe.items():
        parts = np.empty(blocks.shape, dtype=object)
        for index in np.ndindex(blocks.shape):
            lead = tuple(c[i] for c, i in zip(rgb.chunks[:-1], index))
            parts[index] = da.from_delayed(
                solved[index][name], shape=lead + column.shape[1:], dtype=column.dtype
            )
        out[name] = _assembled(parts)
    return out


def _assembled(parts: np.ndarray, axis: int = 0) -> Any:
    """The dask arrays of ``parts`` (an array of blocks along the leading axes) joined into one."""
    import dask.array as da  # noqa: PLC0415

    if parts.ndim == 1:
        return da.concatenate(list(parts), axis=axis)
    return da.concatenate([_assembled(p, axis + 1) for p in parts], axis=axis)


def counts(status: Any) -> Dict[str, int]:
    """Colours by status, summed over the blocks of a dask ``status`` array (computes it)."""
    import dask.array as da  # noqa: PLC0415

    names, n = da.compute(*da.unique(status.ravel(), return_counts=True))
    return {str(k): int(v) for k, v in zip(names, n)}
