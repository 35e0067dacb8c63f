"""The one exception the geometry package raises for a build or export that went wrong.

Holds no geometry; callers show ``str(error)`` (one line naming what failed) to the user.
"""

from __future__ import annotations


class GeometryError(RuntimeError):
    """A mesh or file could not be built correctly; ``str(error)`` is one line naming why."""
