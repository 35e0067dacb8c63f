"""Per-vertex fields and colours of the review mesh: the governing criterion (default),
stress utilisation, strain, sections.

Evaluates solver results at the tube mesh's vertices (vectorised per notch); must not
build or bend meshes itself.
"""

from __future__ import annotations

import numpy as np
from notchtube.geometry.colours import (
    NEUTRAL,
    GoverningField,
    band_of,
    governing_field,
    governing_scale,
    mesh_band_edges,
    notch_field,
    piece_colours,
    scalar_colours,
    strain_scale,
    utilisation_scale,
)
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.tube import TubeMesh
from notchtube.solvers.bending import State

COLOUR_MODES = ("governing", "utilisation", "strain", "sections")
"""Colour modes of the dashboard and the review GLB; the first is the default."""
DEFAULT_COLOUR_MODE = COLOUR_MODES[0]


def beam_roots(mesh: TubeMesh) -> np.ndarray:
    """(n,) int: for every ring vertex on a face shared with notch j's beams, the piece
    index 2j + 1 of that notch; -1 elsewhere. These vertices are the beams' roots, where
    the guided-beam moment peaks (mesh vertices on a notch end belong to the ring)."""
    piece = mesh.piece_index[mesh.faces]
    odd = piece % 2 == 1
    notch_of_face = np.where(odd, piece, -1).max(axis=1)
    touch = (notch_of_face >= 0)[:, None] & ~odd
    out = np.full(len(mesh.vertices), -1)
    out[mesh.faces[touch]] = np.broadcast_to(notch_of_face[:, None], piece.shape)[touch]
    return out


def vertex_utilisation(mesh: TubeMesh, state: State) -> np.ndarray:
    """(n,) utilisation sigma_vm / (sigma_y / SF) under the transverse tip load at every
    vertex of the notches' beams (roots included) for the pose of `state`; the rest of the
    uncut rings (rigid in the model) get 0."""
    from notchtube.solvers.stress import section_stress

    design = state.design
    out = np.zeros(len(mesh.vertices))
    lengths, starts = mesh.piece_lengths, mesh.piece_starts
    roots = beam_roots(mesh)
    z = mesh.vertices[:, 2]
    for j in range(mesh.notch_count):
        k = 2 * j + 1
        inner = np.flatnonzero(mesh.piece_index == k)
        root = np.flatnonzero(roots == k)
        index = np.concatenate([inner, root])
        if not len(index):
            continue
        along = np.clip(2.0 * (z[index] - starts[k]) / lengths[k] - 1.0, -1.0, 1.0)
        result = section_stress(design, state, j, mesh.vertices[index, :2], along)
        out[index] = result.utilisation
    return out


def vertex_strain(mesh: TubeMesh, state: State) -> np.ndarray:
    """(n,) |bending strain| for the pose of `state`: every vertex of notch j carries the
    notch's peak (extreme-fibre) strain `state.strains[j]` from the solver, rest angle
    included, as the dashboard colours it; rings (rigid) carry 0.

    A per-fibre field -(theta/h)(x - x_n) would be zero on every bilateral mesh: its beam
    vertices sit at x = 0 because the beam is narrower than one polygon step."""
    return notch_field(mesh, state.strains)


def pose_governing(state: State) -> GoverningField:
    """The governing criterion per notch at the pose of `state`: the transverse-load stress
    utilisation (x the check's knock-down) against the strain / recoverable strain."""
    from notchtube.solvers.stress import load_response

    stress = load_response(state.design, state.angles).utilisation
    return governing_field(state.design, stress, state.strains)


def vertex_governing(mesh: TubeMesh, state: State) -> np.ndarray:
    """(n,) governing utilisation for the pose of `state`, banded as the dashboard draws it:
    every vertex of notch j and of the halves of its neighbouring rings carries notch j's
    worse criterion; base and tip (rigid, outside every band) carry 0."""
    value = pose_governing(state).value
    band = band_of(mesh.vertices[:, 2], mesh_band_edges(mesh))
    return np.where(band >= 0, value[np.maximum(band, 0)], 0.0)


def vertex_colours(mesh: TubeMesh, state: State, mode: str = DEFAULT_COLOUR_MODE) -> np.ndarray:
    """(n, 4) uint8 RGBA of a colour mode (one of COLOUR_MODES) on the fixed, documented
    scales of geometry.colours."""
    if mode == "governing":
        rgba = scalar_colours(vertex_governing(mesh, state), governing_scale(state.design))
        rgba[band_of(mesh.vertices[:, 2], mesh_band_edges(mesh)) < 0, :3] = NEUTRAL  # rigid
        return rgba
    if mode == "utilisation":
        return scalar_colours(vertex_utilisation(mesh, state), utilisation_scale(state.design))
    if mode == "strain":
        return scalar_colours(vertex_strain(mesh, state), strain_scale(state.design))
    if mode == "sections":
        return piece_colours(mesh.piece_index)
    raise GeometryError(f"colour mode {mode!r} is not one of {', '.join(COLOUR_MODES)}")
