"""Vectorised reductions of values into slots (the fast form of ``numpy.ufunc.at``), and the
dense integer codes of ids that address such slots."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def reduce_into(out: np.ndarray, index: ArrayLike, values: ArrayLike, ufunc=np.add) -> None:
    """``ufunc.at(out, index, values)``, computed by grouping (several times faster).

    Parameters
    ----------
    out : numpy.ndarray
        Accumulator, updated in place; a C-contiguous array of any shape, addressed flat.
    index : array_like of int
        Flat slot of each value in *out*, shape (n,).
    values : array_like
        Values, shape (n,) or a scalar.
    ufunc : numpy.ufunc
        ``numpy.add`` (by ``bincount``), or any reducing ufunc such as ``numpy.minimum`` and
        ``numpy.maximum`` (by sorting and ``ufunc.reduceat``).
    """
    index = np.asarray(index, dtype=np.intp)
    if not len(index):
        return
    flat = out.reshape(-1)
    if not np.shares_memory(flat, out):
        raise ValueError("out must be C-contiguous")
    values = np.broadcast_to(np.asarray(values, dtype=out.dtype), index.shape)
    if ufunc is np.add:
        flat += np.bincount(index, weights=values, minlength=flat.size).astype(out.dtype)
        return
    order = np.argsort(index, kind="stable")
    sorted_index = index[order]
    starts = np.flatnonzero(np.concatenate([[True], sorted_index[1:] != sorted_index[:-1]]))
    slots = sorted_index[starts]
    flat[slots] = ufunc(flat[slots], ufunc.reduceat(values[order], starts))


class VehicleCodes:
    """Dense integer codes of ids (vehicles): 0, 1, 2 … in the order they first appear, the same
    id the same code in every call (a dictionary lookup per id given: give each chunk's distinct
    ids, and index their codes per row)."""

    def __init__(self):
        self._code: dict = {}

    def codes(self, ids) -> np.ndarray:
        """The code of each id (new ids get the next codes, in order)."""
        code = self._code
        return np.fromiter((code.setdefault(v, len(code)) for v in ids), np.intp, len(ids))

    def lookup(self, ids) -> np.ndarray:
        """The code of each id, −1 for an id not seen."""
        code = self._code
        return np.fromiter((code.get(v, -1) for v in ids), np.intp, len(ids))


def period_index(time_s: ArrayLike, period_s: float) -> np.ndarray:
    """The period of each time, floor(t / period_s): 0 for [0, period_s), 1 for the next …

    Parameters
    ----------
    time_s : array_like
        Times [s], finite and ≥ 0.
    period_s : float
        Length of a period [s], > 0.

    Raises
    ------
    ValueError
        If a time is not finite or negative.
    """
    t = np.asarray(time_s, float)
    if not (np.isfinite(t).all() and (t >= 0).all()):
        raise ValueError("time_s must be finite and ≥ 0 s")
    return np.floor(t / period_s).astype(np.int64)

