"""The package's one way of running independent tasks in parallel: :func:`ordered_map`.

Workers are forked (so the function and the items may be closures, worlds,
planners: anything the parent holds), they receive only item indices and send
back only results, and the results come back in the items' order whatever
the number of workers or the order the tasks finish in. A task's result is
therefore the same with one process or many: the benchmark, the placements,
Table 8 and the animations are bit-identical whatever ``processes`` is.
Used by :mod:`fahp.benchmark`, :mod:`fahp.placements`, :mod:`fahp.compare`
and notebook 07's animations.
"""

from __future__ import annotations

import multiprocessing as mp
from typing import Callable, Iterable, Sequence

from . import validate

__all__ = ["ordered_map"]

#: ``(f, items)`` of the running :func:`ordered_map`; forked workers inherit it.
_JOB = None


def _call(i: int):
    f, items = _JOB
    return i, f(items[i])


def ordered_map(f: Callable, items: Iterable, processes: int = 1, order: Sequence[int] | None = None,
                progress: Callable | None = None) -> list:
    """``[f(x) for x in items]``, computed by ``processes`` forked workers.

    Parameters
    ----------
    f : callable
        Applied to each item; its results must be picklable.
    items : iterable
    processes : int
        Worker processes, >= 1; 1 (or a single item) runs in this process.
    order : sequence of int, optional
        The order the item indices are handed out in (e.g. longest first, so
        the workers end together); default the items' order.
    progress : callable, optional
        Wraps the iterator of finished tasks (e.g. a tqdm bar with ``total``).

    Returns
    -------
    list
        The results in the items' order.
    """
    global _JOB
    processes = validate.integer(processes, "processes", minimum=1)
    items = list(items)
    wrap = progress or (lambda it: it)
    if processes == 1 or len(items) <= 1:
        return list(wrap(f(x) for x in items))
    order = range(len(items)) if order is None else order
    _JOB = (f, items)
    try:
        with mp.get_context("fork").Pool(min(processes, len(items))) as pool:
            done = dict(wrap(pool.imap_unordered(_call, order, chunksize=1)))
    finally:
        _JOB = None
    return [done[i] for i in range(len(items))]
