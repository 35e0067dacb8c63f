"""notchtube application layer: the `notchtube` command line and the viser dashboard.

Depends on geometry/ and solvers/; nothing depends on it.
"""
