"""BoundedCache: a per-process memo that keeps only its most recent entries.

Built objects that are expensive and immutable (a workpiece model's closest-point grid, ~60 MB; a
camera calibration's report) are memoised per process so that a process building the same cell
twice (a test module, the benchmark) builds them once. A campaign's worker process builds a new
cell for every trial with other drawn values (camera mounting errors, hence other view points and
another calibration), so an unbounded memo grew by one entry per trial: 10 GB after 160 sanding
trials, when Dask paused the workers (hrc-drake sweep). This one forgets the oldest entry beyond
`max_entries`.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Callable, Generic, Hashable, TypeVar

V = TypeVar("V")


class BoundedCache(Generic[V]):
    """get_or_build(key, build): the memoised value of `key`, built by `build()` on a miss; the
    least recently used entry is dropped beyond max_entries."""

    def __init__(self, max_entries: int) -> None:
        if max_entries < 1:
            raise ValueError(f"max_entries must be >= 1, got {max_entries!r}")
        self.max_entries = int(max_entries)
        self._items: OrderedDict[Hashable, V] = OrderedDict()

    def __contains__(self, key: Hashable) -> bool:
        return key in self._items

    def __len__(self) -> int:
        return len(self._items)

    def get_or_build(self, key: Hashable, build: Callable[[], V]) -> V:
        if key in self._items:
            self._items.move_to_end(key)
            return self._items[key]
        value = build()
        self._items[key] = value
        while len(self._items) > self.max_entries:
            self._items.popitem(last=False)
        return value

    def clear(self) -> None:
        self._items.clear()
