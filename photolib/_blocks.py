"""The one block/thread map behind photolib's batch computations.

Large batches (points to intersect, rays to monoplot, rows of an output grid) are cut into blocks
so that the temporaries stay small and in cache, and the blocks run on a few threads: NumPy
releases the GIL inside its loops, so two cores are used without copying data to processes.

>>> list(block_starts(10, 4))
[0, 4, 8]
>>> block_map(lambda s: s * 10, block_starts(10, 4), threads=2)
[0, 40, 80]
>>> list(block_imap(lambda s: s, range(5), threads=2))
[0, 1, 2, 3, 4]
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

__all__ = ["THREADS", "block_starts", "block_map", "block_imap"]

T = TypeVar("T")

#: Threads used for block-wise batches (NumPy releases the GIL); at most 4.
THREADS = min(4, os.cpu_count() or 1)


def block_starts(n: int, block: int) -> range:
    """The first index of every block of ``block`` items in a batch of ``n``."""
    return range(0, int(n), max(1, int(block)))


def block_map(work: Callable[[int], T], starts: Iterable[int], *, threads: int = THREADS) -> list[T]:
    """``[work(s) for s in starts]``, computed on up to ``threads`` threads, results in order.

    An exception in a block, or a ``KeyboardInterrupt`` in the calling thread, cancels the blocks
    not yet started and is raised at once (the blocks running finish in the background).
    """
    starts = list(starts)
    if threads <= 1 or len(starts) <= 1:
        return [work(s) for s in starts]
    pool = ThreadPoolExecutor(max_workers=threads)
    try:
        results = list(pool.map(work, starts))
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    return results


def block_imap(work: Callable[[int], T], starts: Iterable[int], *, threads: int = THREADS) -> Iterator[T]:
    """Yield ``work(s)`` for each start in order, keeping at most ``threads + 1`` blocks in flight.

    For streaming outputs (an orthophoto written row block by row block): memory stays bounded by
    the blocks in flight, whatever the size of the whole grid.  When the consumer stops early
    (an exception, ``KeyboardInterrupt``, or closing the generator), the blocks not yet started
    are cancelled and the generator returns without waiting for the running ones.
    """
    starts = list(starts)
    if threads <= 1 or len(starts) <= 1:
        for s in starts:
            yield work(s)
        return
    pool = ThreadPoolExecutor(max_workers=threads)
    pending: deque = deque()
    try:
        for s in starts:
            pending.append(pool.submit(work, s))
            if len(pending) > threads:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()
    finally:
        for f in pending:
            f.cancel()
        pool.shutdown(wait=not pending, cancel_futures=True)
