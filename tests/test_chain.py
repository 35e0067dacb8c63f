"""solvers/chain.py: the batched (poses x notches) chain equals the per-pose `Chain`, and
the stress levers are built on it."""

from __future__ import annotations

import numpy as np
import pytest
from notchtube.solvers import Design
from notchtube.solvers.bending import segment_model
from notchtube.solvers.chain import Chain


@pytest.mark.parametrize("preset", ["default", "unilateral-wrist"])
def test_batched_chain_equals_per_pose_chains(preset: str) -> None:
    design = Design.preset(preset).with_values({"notches.rest_angle": 1.0})
    model = segment_model(design)
    rng = np.random.default_rng(7)
    angles = rng.uniform(-0.2, 1.0, (9, model.count)) * model.closure
    angles[0] = 0.0  # straight: the sinc limits
    batch = model.layout.batch(angles)
    assert len(batch) == len(angles)
    for p, theta in enumerate(angles):
        one = Chain.from_design(design, theta)
        got = batch.chain(p)
        for name in ("starts", "lengths", "angles", "neutral_x", "headings"):
            assert np.array_equal(getattr(got, name), getattr(one, name)), name
        assert np.allclose(got.points, one.points, rtol=0.0, atol=1e-12)
        assert np.allclose(got.rotations, one.rotations, rtol=0.0, atol=1e-15)
        tip = one.tip_point()[0]
        assert np.allclose(
            [batch.tip_points()[p].imag, batch.tip_points()[p].real], tip, atol=1e-12
        )
        # The tube-axis point halfway along each notch, against the chain's point map.
        mid, frame = batch.notch_axis_points(0.5)
        z = one.starts[1::2] + 0.5 * one.lengths[1::2]
        mapped = one.map_points(np.column_stack([np.zeros_like(z), np.zeros_like(z), z]))
        assert np.allclose(mid[p].imag, mapped[:, 0], atol=1e-12)
        assert np.allclose(mid[p].real, mapped[:, 2], atol=1e-12)
        assert np.allclose(np.angle(frame[p]), one.heading_at(z), atol=1e-12)
    assert np.allclose(np.angle(batch.rotations[:, -1]), angles.sum(axis=1), atol=1e-12)


def test_stress_levers_use_the_chain() -> None:
    """The jaw point of the stress model is the chain's tip frame moved by the gripper
    length along the tip tangent."""
    from notchtube.solvers.stress._field import levers
    from notchtube.solvers.stress._segment import segment

    design = Design.default()
    seg = segment(design)
    theta = np.linspace(0.0, 1.0, seg.count) * seg.closure
    lev = levers(seg, theta[None, :])
    frame = Chain.from_design(design, theta).frame_at(
        design.notches.segment_length + design.gripper.length
    )
    # r_z at the proximal face of notch 1 (its frame is the straight base frame).
    start = design.notches.base_length
    assert lev.axial[0, 0, 0] == pytest.approx(frame[2, 3] - start, abs=1e-12)
    assert lev.lateral[0, 0, 0] == pytest.approx(frame[0, 3], abs=1e-12)
