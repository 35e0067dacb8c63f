"""A small thread-safe LRU cache that builds each missing entry once, even under contention.

Keys must be hashable; values are shared between callers, so they must be immutable.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

T = TypeVar("T")


class BuildCache(Generic[T]):
    """Least-recently-used cache of `size` entries with one build per key at a time.

    Two threads asking for the same missing key wait for one build; different keys build
    concurrently. A failed build caches nothing and raises; a caller that was waiting builds again.
    """

    def __init__(self, size: int) -> None:
        self.size = size
        self._entries: OrderedDict[Hashable, T] = OrderedDict()
        self._building: dict[Hashable, threading.Lock] = {}
        self._lock = threading.Lock()
        self.hits = 0
        """Lookups answered from the cache."""
        self.misses = 0
        """Lookups that ran (or waited for) a build."""

    def get(self, key: Hashable, build: Callable[[], T]) -> T:
        """The cached value for `key`, calling `build()` once if it is missing."""
        with self._lock:
            if key in self._entries:
                self._entries.move_to_end(key)
                self.hits += 1
                return self._entries[key]
            self.misses += 1
            key_lock = self._building.setdefault(key, threading.Lock())
        with key_lock:
            with self._lock:
                if key in self._entries:
                    self._entries.move_to_end(key)
                    return self._entries[key]
            try:
                value = build()
            except BaseException:
                with self._lock:
                    self._building.pop(key, None)
                raise
            with self._lock:
                self._entries[key] = value
                self._building.pop(key, None)
                while len(self._entries) > self.size:
                    self._entries.popitem(last=False)
            return value

    def clear(self) -> None:
        """Forget every entry (tests and benchmarks)."""
        with self._lock:
            self._entries.clear()
