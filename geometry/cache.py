"""The build cache of geometry/ and app/: `solvers.cache.BuildCache`, re-exported here.

Holds no code of its own; the one implementation lives in solvers/ (everything may use it).
"""

from notchtube.solvers.cache import BuildCache

__all__ = ["BuildCache"]
