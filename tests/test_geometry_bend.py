"""Tests of the bent review mesh (vertex map, tip check, strain) and its colours and legend."""

from __future__ import annotations

import io

import numpy as np
import pytest
from notchtube.geometry.bend import TIP_TOLERANCE_MM, bend_tube, chain_for
from notchtube.geometry.colours import (
    NOTCH_COLOURS,
    OVERSTRAIN,
    PLATEAU,
    UNKNOWN,
    VIRIDIS,
    legend,
    notch_field,
    piece_colours,
    scalar_colours,
    strain_scale,
    utilisation_scale,
)
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.tube import tube_mesh
from notchtube.solvers.design import Design
from PIL import Image

D1 = Design.default()


class ReferenceChain:
    """A plain, loop-per-piece chain (test-only): rings rigid; a notch of width h bent by
    theta turns each cross-section about the centre of curvature (x_n + h/theta, z = 0), so
    the neutral fibre x = x_n keeps its length."""

    def __init__(self, design: Design, angles: np.ndarray, neutral_x: np.ndarray) -> None:
        n = design.notches
        self.pieces = [(0.0, n.base_length, 0.0, 0.0)]
        for j, (s, h) in enumerate(zip(n.notch_starts, n.widths, strict=True)):
            following = n.spacings[j] if j < n.count - 1 else n.tip_length
            self.pieces.append((s, h, float(angles[j]), float(neutral_x[j])))
            self.pieces.append((s + h, following, 0.0, 0.0))
        self.frames = [np.eye(4)]
        for _, length, theta, xn in self.pieces:
            end = self._local(np.array([[0.0, 0.0, length]]), length, theta, xn)[0]
            step = _rot_y(theta)
            step[:3, 3] = end
            self.frames.append(self.frames[-1] @ step)

    @staticmethod
    def _local(p: np.ndarray, length: float, theta: float, xn: float) -> np.ndarray:
        if theta == 0.0:
            return p.copy()
        rho = length / theta
        phi = theta * p[:, 2] / length
        out = p.copy()
        out[:, 0] = xn + rho + (p[:, 0] - xn - rho) * np.cos(phi)
        out[:, 2] = -(p[:, 0] - xn - rho) * np.sin(phi)
        return out

    def map_points(self, points: np.ndarray) -> np.ndarray:
        out = np.empty_like(points)
        for k, (start, length, theta, xn) in enumerate(self.pieces):
            last = k == len(self.pieces) - 1
            sel = (points[:, 2] >= start) & ((points[:, 2] < start + length) | last)
            local = points[sel] - [0.0, 0.0, start]
            q = self._local(local, length, theta, xn)
            out[sel] = q @ self.frames[k][:3, :3].T + self.frames[k][:3, 3]
        return out

    def tip_frame(self) -> np.ndarray:
        return self.frames[-1]


def _rot_y(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    out = np.eye(4)
    out[:3, :3] = [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
    return out


def _angles(design: Design, total_deg: float = 90.0) -> np.ndarray:
    n = design.notches.count
    weights = np.linspace(1.2, 0.8, n)
    return np.radians(total_deg) * weights / weights.sum()


@pytest.mark.parametrize("count", [1, 12, 20])
def test_reference_chain_tip_matches_the_bent_mesh(count: int) -> None:
    d = D1.with_values({"notches.count": count})
    mesh = tube_mesh(d)
    chain = ReferenceChain(d, _angles(d), np.zeros(count))
    bent = bend_tube(mesh, chain)
    assert bent.tip_error_mm < 1e-9 and bent.tip_plane_error_mm < 1e-9
    assert np.allclose(bent.tip_centroid, chain.tip_frame()[:3, 3], atol=TIP_TOLERANCE_MM)
    # 90 degrees in total: the tip tangent is +x.
    assert np.allclose(bent.tip_frame[:3, 2], [1.0, 0.0, 0.0], atol=1e-12)
    assert bent.faces is mesh.faces


def test_rigid_pieces_stay_rigid_and_straight_is_identity() -> None:
    d = D1
    mesh = tube_mesh(d)
    straight = bend_tube(mesh, ReferenceChain(d, np.zeros(12), np.zeros(12)))
    assert np.allclose(straight.vertices, mesh.vertices, atol=1e-12)
    bent = bend_tube(mesh, ReferenceChain(d, _angles(d), np.zeros(12)))
    ring = mesh.piece_index == 4
    a, b = mesh.vertices[ring], bent.vertices[ring]
    da = np.linalg.norm(a[:, None] - a[None, :50], axis=-1)
    db = np.linalg.norm(b[:, None] - b[None, :50], axis=-1)
    assert np.allclose(da, db, atol=1e-9)


def test_a_chain_of_another_design_is_caught() -> None:
    mesh = tube_mesh(D1)
    longer = D1.with_values({"notches.tip_length": 1.05})
    with pytest.raises(GeometryError, match="tip"):
        bend_tube(mesh, ReferenceChain(longer, _angles(D1), np.zeros(12)))


def test_solvers_chain_agrees_with_the_reference() -> None:
    for values in ({}, {"notches.count": 20}):
        d = D1.with_values(values)
        mesh = tube_mesh(d)
        angles = _angles(d, 120.0)
        real = bend_tube(mesh, chain_for(d, angles))
        ref = bend_tube(mesh, ReferenceChain(d, angles, np.zeros(d.notches.count)))
        assert real.tip_error_mm <= TIP_TOLERANCE_MM
        assert np.allclose(real.vertices, ref.vertices, atol=1e-9)


def test_solvers_chain_unilateral_tip() -> None:
    d = D1.with_values({"notches.pattern": "unilateral", "notches.depth": 2.4})
    bent = bend_tube(tube_mesh(d), chain_for(d, _angles(d, 60.0)))
    assert bent.tip_error_mm <= TIP_TOLERANCE_MM and bent.tip_plane_error_mm <= TIP_TOLERANCE_MM


def test_chain_for_checks_the_angle_count() -> None:
    with pytest.raises(GeometryError, match="12"):
        chain_for(D1, np.zeros(3))


def test_bend_stretches_axial_edges_by_the_fibre_strain() -> None:
    d = D1.with_values({"notches.pattern": "unilateral", "notches.depth": 2.4})
    mesh = tube_mesh(d)
    angles = _angles(d, 60.0)
    neutral = np.full(d.notches.count, -0.3)
    bent = bend_tube(mesh, ReferenceChain(d, angles, neutral))
    # Closed form: in notch j (width h_j, angle theta_j, neutral axis x_n) a fibre at x has
    # strain -(theta_j / h_j)(x - x_n); rings are rigid.
    k = mesh.piece_index
    curvature = np.zeros(len(mesh.piece_starts))
    curvature[1::2] = angles / mesh.piece_lengths[1::2]
    strain = -curvature[k] * (mesh.vertices[:, 0] - np.where(k % 2 == 1, -0.3, 0.0))
    edges = np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]], mesh.faces[:, [2, 0]]])
    a, b = mesh.vertices[edges[:, 0]], mesh.vertices[edges[:, 1]]
    same_notch = (mesh.piece_index[edges[:, 0]] == mesh.piece_index[edges[:, 1]]) & (
        mesh.piece_index[edges[:, 0]] % 2 == 1
    )
    axial = same_notch & np.all(np.abs(a[:, :2] - b[:, :2]) < 1e-12, axis=1)
    assert axial.sum() > 100
    e = edges[axial]
    stretch = np.linalg.norm(bent.vertices[e[:, 0]] - bent.vertices[e[:, 1]], axis=1) / (
        np.linalg.norm(mesh.vertices[e[:, 0]] - mesh.vertices[e[:, 1]], axis=1)
    )
    # Chord of an arc vs its length: (1 + strain)(1 - dphi^2 / 24), dphi <= 0.02 rad here.
    assert np.allclose(stretch - 1.0, strain[e[:, 0]], atol=1e-4)
    assert (strain[mesh.piece_index % 2 == 0] == 0).all()
    notch = mesh.piece_index % 2 == 1
    # Fibres on the cable (+x) side of the neutral axis shorten; the spine here lies beyond it.
    assert np.array_equal(np.sign(strain[notch]), -np.sign(mesh.vertices[notch, 0] + 0.3))


# -- colours ----------------------------------------------------------------------------


def test_utilisation_scale_bands() -> None:
    scale = utilisation_scale(D1)
    # sigma(6 %) = 450 + 2500 (0.06 - 0.009) = 577.5 MPa -> utilisation 1.2833 at SF 1.
    assert scale.recoverable_limit == pytest.approx(577.5 / 450.0)
    assert utilisation_scale(D1.with_values({"load.safety_factor": 2})).recoverable_limit == (
        pytest.approx(2 * 577.5 / 450.0)
    )
    c = scalar_colours(np.array([0.0, 1.0, 1.0 + 1e-9, 577.5 / 450.0, 1.3, -0.5, np.nan]), scale)
    assert c.dtype == np.uint8 and c.shape == (7, 4) and (c[:, 3] == 255).all()
    assert (c[0, :3] == VIRIDIS[0].round()).all() and (c[1, :3] == VIRIDIS[-1].round()).all()
    assert (c[2, :3] == PLATEAU[0]).all() and (c[3, :3] == PLATEAU[-1]).all()
    assert (c[4, :3] == OVERSTRAIN).all()
    assert (c[5] == scalar_colours(np.array([0.5]), scale)[0]).all()  # magnitude
    assert (c[6, :3] == UNKNOWN).all()


def test_elastic_band_is_viridis() -> None:
    """Published viridis sRGB (matplotlib) at 0, 1/4, 1/2, 3/4, 1, within rounding."""
    reference = [(68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (253, 231, 37)]
    scale = utilisation_scale(D1)
    rgb = scalar_colours(np.linspace(0.0, 1.0, 5), scale)[:, :3].astype(int)
    assert np.abs(rgb - np.array(reference)).max() <= 1


def test_elastic_band_gets_lighter_monotonically() -> None:
    scale = strain_scale(D1)
    rgb = scalar_colours(np.linspace(0, scale.elastic_limit, 200), scale)[:, :3] / 255.0
    luminance = rgb @ np.array([0.2126, 0.7152, 0.0722])
    assert (np.diff(luminance) >= -1e-3).all() and luminance[-1] > 4 * luminance[0]


def test_piece_colours_alternate() -> None:
    c = piece_colours(np.arange(7))
    assert (c[1, :3] == NOTCH_COLOURS[0]).all() and (c[3, :3] == NOTCH_COLOURS[1]).all()
    assert not (c[1] == c[3]).all() and not (c[0] == c[2]).all()
    assert not (c[0] == c[1]).all()


def test_notch_field_maps_notch_values_to_vertices() -> None:
    mesh = tube_mesh(D1)
    values = notch_field(mesh, np.arange(1, 13, dtype=float), ring_value=-1.0)
    notch = mesh.piece_index % 2 == 1
    assert np.array_equal(values[notch], (mesh.piece_index[notch] + 1) / 2)
    assert (values[~notch] == -1.0).all()
    with pytest.raises(GeometryError):
        notch_field(mesh, np.ones(3))


@pytest.mark.parametrize("which", ["utilisation", "strain", "sections"])
def test_legend_text_and_png(which: str) -> None:
    scale = {"utilisation": utilisation_scale(D1), "strain": strain_scale(D1), "sections": None}
    item = legend(scale[which])
    assert item.png.startswith(b"\x89PNG\r\n\x1a\n")
    image = Image.open(io.BytesIO(item.png))
    assert image.size == (320, 64)
    if which == "strain":
        assert "0.9 %" in item.text and "6 %" in item.text and "magenta" in item.text
    if which == "sections":
        assert "notch" in item.text
