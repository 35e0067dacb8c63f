"""The software renderer (geometry/render.py): silhouettes of known area, z-buffer
occlusion, Lambert shading, colour interpolation, culling, framing and errors."""

from __future__ import annotations

import io

import numpy as np
import pytest
import trimesh
from notchtube.geometry.errors import GeometryError
from notchtube.geometry.render import (
    AMBIENT,
    RenderMesh,
    View,
    camera_basis,
    from_trimesh,
    render,
)
from PIL import Image

WHITE = (255, 255, 255)


def pixels(png: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(png)) as image:
        return np.asarray(image.convert("RGB"), dtype=float)


def square(z: float, colour: tuple[int, int, int], half: float = 1.0) -> RenderMesh:
    """A square in the plane z = const, normal +z (counter-clockwise seen from +z)."""
    v = np.array([[-half, -half, z], [half, -half, z], [half, half, z], [-half, half, z]])
    f = np.array([[0, 1, 2], [0, 2, 3]])
    return RenderMesh(v, f, np.tile(np.array(colour, np.uint8), (4, 1)))


@pytest.mark.parametrize(
    "direction",
    [(1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (1.0, 1.0, 1.0), (0.3, -0.5, 2.0), (-2.0, 0.7, 0.1)],
)
def test_unit_cube_silhouette_area_is_the_sum_of_the_direction_cosines(direction) -> None:
    """An orthographic view of the unit cube along unit d covers |dx| + |dy| + |dz|."""
    cube = from_trimesh(trimesh.creation.box((1.0, 1.0, 1.0)))
    image = render([cube], View("cube", direction), 300, 300, pixels_per_unit=120.0)
    d = np.asarray(direction) / np.linalg.norm(direction)
    area = image.coverage.sum() / image.pixels_per_unit**2
    assert area == pytest.approx(np.abs(d).sum(), rel=0.01)
    # the PNG shows exactly that coverage: background outside, the cube inside
    rgb = pixels(image.png)
    assert rgb.shape == (300, 300, 3)
    assert np.all(rgb[image.coverage == 0.0] == 255.0)
    assert np.all(rgb[image.coverage == 1.0].max(axis=1) < 255.0)


def test_scaled_box_area_scales_with_its_faces() -> None:
    """A 2 x 3 x 5 box seen along z covers 6 units², along x 15, whatever the scale."""
    box = from_trimesh(trimesh.creation.box((2.0, 3.0, 5.0)))
    for direction, expected in (((0, 0, 1), 6.0), ((1, 0, 0), 15.0), ((0, 1, 0), 10.0)):
        image = render([box], View("box", direction, up=(0, 1, 0)), 400, 400)
        assert image.coverage.sum() / image.pixels_per_unit**2 == pytest.approx(expected, rel=0.01)


def test_nearer_surface_wins_in_either_drawing_order() -> None:
    """Z-buffer: seen from +z (looking along -z), the square at z = 1 hides the one at 0."""
    near, far = square(1.0, (255, 0, 0)), square(0.0, (0, 0, 255), half=2.0)
    view = View("top", (0.0, 0.0, -1.0), up=(0.0, 1.0, 0.0))
    for order in ([near, far], [far, near]):
        rgb = pixels(render(order, view, 200, 200, pixels_per_unit=40.0).png)
        centre, corner = rgb[100, 100], rgb[100, 100 + 60]  # 1.5 units right: only far
        assert centre[0] > 0 and centre[1] == 0 and centre[2] == 0
        assert corner[2] > 0 and corner[0] == 0 and corner[1] == 0


def test_lambert_shading_is_ambient_plus_cosine_to_the_light() -> None:
    """A face turned away from the light is darker, by AMBIENT + (1 - AMBIENT)|n·l|."""
    view = View("top", (0.0, 0.0, -1.0), up=(0.0, 1.0, 0.0))
    basis = camera_basis(view)
    light = -basis[2] + 0.45 * basis[1] - 0.3 * basis[0]
    light /= np.linalg.norm(light)
    flat = pixels(render([square(0.0, (200, 200, 200))], view, 50, 50).png)[25, 25]
    expected = 200.0 * (AMBIENT + (1.0 - AMBIENT) * abs(light[2]))
    assert flat == pytest.approx(np.full(3, expected), abs=1.0)
    tilted = square(0.0, (200, 200, 200))
    angle = np.radians(60.0)
    turn = np.array(
        [[1, 0, 0], [0, np.cos(angle), -np.sin(angle)], [0, np.sin(angle), np.cos(angle)]]
    )
    rotated = RenderMesh(tilted.vertices @ turn.T, tilted.faces, tilted.colours)
    normal = turn @ np.array([0.0, 0.0, 1.0])
    dim = pixels(render([rotated], view, 50, 50).png)[25, 25]
    assert dim == pytest.approx(
        np.full(3, 200.0 * (AMBIENT + (1.0 - AMBIENT) * abs(normal @ light))), abs=1.0
    )


def test_vertex_colours_are_interpolated_across_a_face() -> None:
    """At the centroid of a red-green-blue triangle each channel is a third of the lit
    colour."""
    v = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    colours = np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255]], np.uint8)
    mesh = RenderMesh(v, np.array([[0, 1, 2]]), colours)
    view = View("top", (0.0, 0.0, -1.0), up=(0.0, 1.0, 0.0))
    image = render([mesh], view, 301, 301, pixels_per_unit=300.0, margin=0.0, supersample=1)
    rgb = pixels(image.png)
    # centroid (1/3, 1/3) relative to the centre of the bounding box (0.5, 0.5)
    col = round(150.5 + (1 / 3 - 0.5) * 300.0 - 0.5)
    row = round(150.5 - (1 / 3 - 0.5) * 300.0 - 0.5)
    lit = rgb[row, col]
    assert lit[0] == pytest.approx(lit[1], abs=3.0) and lit[1] == pytest.approx(lit[2], abs=3.0)
    assert 0.0 < lit[0] < 255.0 / 3.0 + 1.0


def test_back_faces_are_culled_and_drawn_when_asked() -> None:
    """A square facing away from the camera vanishes with culling, shows without."""
    view = View("below", (0.0, 0.0, 1.0), up=(0.0, 1.0, 0.0))  # looking up at a +z normal
    mesh = square(0.0, (10, 200, 10))
    assert render([mesh], view, 64, 64).coverage.sum() == 0.0
    assert render([mesh], view, 64, 64, cull=False).coverage.sum() > 0.5 * 64 * 64


def test_fitted_view_fills_the_image_less_the_margin() -> None:
    cube = from_trimesh(trimesh.creation.box((1.0, 1.0, 1.0)))
    image = render([cube], View("front", (0.0, 1.0, 0.0)), 400, 200, margin=0.1)
    rows, cols = np.nonzero(image.coverage > 0.5)
    assert rows.max() - rows.min() + 1 == pytest.approx(0.8 * 200, abs=2)  # height limits
    assert cols.max() - cols.min() + 1 == pytest.approx(0.8 * 200, abs=2)
    assert image.pixels_per_unit == pytest.approx(160.0)


def test_bad_input_is_a_geometry_error() -> None:
    cube = from_trimesh(trimesh.creation.box((1.0, 1.0, 1.0)))
    with pytest.raises(GeometryError, match="image"):
        render([cube], View("v", (1, 0, 0)), 0, 10)
    with pytest.raises(GeometryError, match="no direction"):
        render([cube], View("v", (0, 0, 0)), 10, 10)
    bad = RenderMesh(np.zeros((3, 3)), np.array([[0, 1, 5]]))
    with pytest.raises(GeometryError, match="face index"):
        render([bad], View("v", (1, 0, 0)), 10, 10)
    empty = render([], View("v", (1, 0, 0)), 10, 10)
    assert np.all(pixels(empty.png) == 255.0) and empty.coverage.sum() == 0.0
