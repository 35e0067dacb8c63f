"""Hybrid gripper mechanics (docs/model.md §8): three-bar lever kinematics/statics, V-groove seat.

Pure numpy on a validated `Gripper`; must not import geometry/, app/, a mesh or a UI.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from notchtube.solvers.design import DesignError, Gripper
from numpy.typing import ArrayLike

JAW_CURVE_POINTS = 61
"""Jaw angles sampled over [0, max_jaw_angle] when `jaw_force_curve` is given none."""

_SEAT_TOL_MM = 1e-9
"""mm, slack on the flank-length test so a needle that needs exactly the flank seats."""

JAW_FLOOR = 0.15
"""Fraction of the tube's outer radius left as fixed-jaw material under the groove's apex:
the fixed jaw fills at most the half of the tube's envelope below its face (r_o thick), so
the groove may be at most (1 - JAW_FLOOR) r_o deep."""


# ----------------------------------------------------------------------------------------
# Three-bar lever
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LinkagePose:
    """Lever pose at one or more jaw angles (arrays of the input's shape)."""

    jaw_angle_deg: np.ndarray
    """ψ, deg jaw opening (0 = closed)."""
    gamma_deg: np.ndarray
    """γ = γ₀ + ψ, deg between O-C and the pull-rod axis (towards B)."""
    beta_deg: np.ndarray
    """β, deg between the coupler B-C and the pull-rod axis (a sin γ = b sin β)."""
    slider_position_mm: np.ndarray
    """x_B = a cos γ + b cos β, mm from O to the pull-rod pin B along the axis."""
    force_ratio: np.ndarray
    """F_j / F_in = (a/L_j) sin(γ + β) / cos β at the jaw contact point L_j."""


def linkage_pose(gripper: Gripper, jaw_angle_deg: ArrayLike) -> LinkagePose:
    """Position kinematics and force ratio of the lever, vectorised over jaw angles (deg).

    Lever plane, origin at the jaw pivot O; lengths mm. The pull-rod axis runs through O and
    points from O towards the pull-rod pin B (proximally, into the tube). The tail pin C is at
    ``a (cos γ, sin γ)`` with ``γ = γ₀ + ψ`` (``γ₀ = gripper.lever_angle``, ψ the opening),
    B on the axis at ``x_B = a cos γ + b cos β`` from O, with the coupler angle
    ``β = asin(a sin γ / b)`` on the branch ``|β| < 90°`` (B beyond C).
    ``dx_B/dψ = -a sin(γ + β) / cos β < 0``: opening moves B towards O, so **pulling the rod
    (x_B increasing) closes the jaw**, and a rod tension ``F_in`` squeezes with
    ``F_j = F_in (a/L_j) sin(γ + β) / cos β`` at ``L_j`` (virtual work
    ``F_j L_j dψ = F_in dx_B``); the ratio is positive while the linkage is short of toggle.

    Raises `DesignError` on ``gripper.jaw_angle`` for an angle outside [0, max_jaw_angle].
    """
    psi_deg = np.asarray(jaw_angle_deg, dtype=float)
    _check_jaw_angles(gripper, psi_deg)
    a, b = gripper.lever_arm, gripper.coupler_length
    gamma = np.radians(gripper.lever_angle + psi_deg)
    beta = np.arcsin(a * np.sin(gamma) / b)
    return LinkagePose(
        jaw_angle_deg=psi_deg,
        gamma_deg=np.degrees(gamma),
        beta_deg=np.degrees(beta),
        slider_position_mm=a * np.cos(gamma) + b * np.cos(beta),
        force_ratio=(a / gripper.jaw_length) * np.sin(gamma + beta) / np.cos(beta),
    )


def stroke_mm(gripper: Gripper) -> float:
    """Pull-rod travel from fully open (ψ = max_jaw_angle) to closed (ψ = 0), mm (> 0: a pull)."""
    x_b = linkage_pose(gripper, [0.0, gripper.max_jaw_angle]).slider_position_mm
    return float(x_b[0] - x_b[1])


@dataclass(frozen=True)
class LeverResult:
    """Frictionless statics of the lever at one jaw angle and pull-rod force."""

    input_force_n: float
    """F_in, N pull-rod tension."""
    jaw_angle_deg: float
    """ψ, deg jaw opening."""
    jaw_force_n: float
    """F_j, N normal squeeze at the jaw contact point L_j."""
    force_ratio: float
    """F_j / F_in (dimensionless)."""
    gamma_deg: float
    """γ, deg."""
    beta_deg: float
    """β, deg."""
    slider_position_mm: float
    """x_B, mm from O to the pull-rod pin."""


def lever_force(gripper: Gripper, input_force_n: float, jaw_angle_deg: float) -> LeverResult:
    """Jaw force (N) at L_j for a pull-rod tension (N) at a jaw opening (deg)."""
    _check_input_force(input_force_n)
    pose = linkage_pose(gripper, jaw_angle_deg)
    ratio = float(pose.force_ratio)
    return LeverResult(
        input_force_n=float(input_force_n),
        jaw_angle_deg=float(jaw_angle_deg),
        jaw_force_n=float(input_force_n) * ratio,
        force_ratio=ratio,
        gamma_deg=float(pose.gamma_deg),
        beta_deg=float(pose.beta_deg),
        slider_position_mm=float(pose.slider_position_mm),
    )


@dataclass(frozen=True)
class JawForceCurve:
    """Jaw force vs jaw angle for several input forces (the paper's validation figure)."""

    input_forces_n: np.ndarray
    """F_in, N, shape (k,): one curve each."""
    jaw_angles_deg: np.ndarray
    """ψ, deg, shape (m,): the abscissa."""
    force_ratio: np.ndarray
    """F_j / F_in, shape (m,)."""
    jaw_force_n: np.ndarray
    """F_j, N, shape (k, m): row i is the curve for input_forces_n[i]."""

    def to_dict(self) -> dict[str, list]:
        """Plain lists for JSON."""
        return {key: value.tolist() for key, value in asdict(self).items()}


def jaw_force_curve(
    gripper: Gripper, input_forces_n: ArrayLike, jaw_angles_deg: ArrayLike | None = None
) -> JawForceCurve:
    """Jaw force (N) over jaw angles (deg; default `JAW_CURVE_POINTS` over the range)."""
    forces = np.atleast_1d(np.asarray(input_forces_n, dtype=float))
    _check_input_force(forces)
    if jaw_angles_deg is None:
        jaw_angles_deg = np.linspace(0.0, gripper.max_jaw_angle, JAW_CURVE_POINTS)
    pose = linkage_pose(gripper, np.atleast_1d(np.asarray(jaw_angles_deg, dtype=float)))
    return JawForceCurve(
        input_forces_n=forces,
        jaw_angles_deg=pose.jaw_angle_deg,
        force_ratio=pose.force_ratio,
        jaw_force_n=np.outer(forces, pose.force_ratio),
    )


# ----------------------------------------------------------------------------------------
# V-groove needle seat
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Groove:
    """The V-groove in the fixed jaw (apex at L_n, `depth_mm` below the jaw face)."""

    position_mm: float
    """L_n, mm from the pivot O to the groove's apex along the jaw face."""
    half_angle_deg: float
    """φ, deg between each flank and the groove's bisector."""
    depth_mm: float
    """mm from the jaw face down to the apex."""
    width_mm: float
    """mm across the groove's mouth in the jaw face, 2 depth tan φ."""
    flank_length_mm: float
    """mm from the apex up each flank to the jaw face, depth / cos φ."""
    derived: bool
    """True when the depth was derived from the largest needle (no design key yet)."""


def groove_geometry(gripper: Gripper, groove_depth_mm: float | None = None) -> Groove:
    """The groove; without `groove_depth_mm` (mm), just deep enough to seat the largest needle.

    Jaw plane, origin at the pivot O: ``s`` along the fixed jaw's face towards its tip, ``n``
    normal to it into the gap. The groove's apex is at ``(L_n, -depth)`` and each flank makes
    the half-angle φ with the bisector, so a needle of radius r seated on both flanks has its
    centre r / sin φ above the apex and touches each flank r cot φ from the apex. Assumption:
    the moving jaw's clamping face is a straight line through O at angle ψ (``n = s tan ψ``);
    at ψ = 0 it lies on the fixed jaw's face, which is the groove's top plane ``n = 0``.

    The derived depth puts the largest needle's flank contacts exactly at the groove's mouth
    (``r_max cos²φ / sin φ``, mouth width ``2 r_max cos φ``), which keeps the smaller needles
    as proud of the jaw face as a seat for all of them allows. Raises `DesignError` when the
    groove's mouth would run past the pivot or the jaw's contact point.
    """
    phi = np.radians(gripper.groove_half_angle)
    derived = groove_depth_mm is None
    if groove_depth_mm is None:
        r_max = 0.5 * max(gripper.needle_diameters)
        depth = r_max * np.cos(phi) ** 2 / np.sin(phi)
    else:
        depth = float(groove_depth_mm)
        if not (np.isfinite(depth) and depth > 0.0):
            raise ValueError(f"groove_depth_mm must be a finite number > 0 mm, got {depth!r}")
    width = 2.0 * depth * np.tan(phi)
    l_n, l_j = gripper.groove_position, gripper.jaw_length
    if not (l_n - 0.5 * width > 0.0 and l_n + 0.5 * width <= l_j):
        source = "derived from the largest needle" if derived else "given"
        raise DesignError(
            "gripper.groove_position",
            f"{l_n:g} mm puts the {width:.4g} mm wide groove mouth ({source}) outside the jaw; "
            f"it must lie within (0, jaw_length {l_j:g}] mm from the pivot",
        )
    return Groove(
        position_mm=l_n,
        half_angle_deg=gripper.groove_half_angle,
        depth_mm=float(depth),
        width_mm=float(width),
        flank_length_mm=float(depth / np.cos(phi)),
        derived=derived,
    )


@dataclass(frozen=True)
class NeedleSeat:
    """How one needle sits in the groove and where the moving jaw closes on it."""

    diameter_mm: float
    """Needle OD, mm."""
    seated: bool
    """Both groove contacts lie on the flanks (else the needle rests on the mouth's edges)."""
    contact_jaw_angle_deg: float
    """ψ, deg at which the moving jaw touches the needle top: the third contact point."""
    centre_height_mm: float
    """mm from the groove's apex up to the needle centre (r / sin φ when seated)."""
    flank_contact_mm: float
    """mm from the apex along each flank to the groove contact (r cot φ when seated)."""
    protrusion_mm: float
    """mm the needle top stands proud of the jaw face."""
    jaw_contact_mm: float
    """mm from the pivot along the moving jaw to its contact with the needle."""
    force_ratio: float
    """F_n / F_in: lever law at the contact angle with L_n in place of L_j."""
    jaw_force_n: float
    """F_n, N squeeze on the needle at the input force."""

    def to_dict(self) -> dict[str, float | bool]:
        """JSON keys; `diameter_mm`, `seated` and `contact_jaw_angle_deg` are the contract."""
        return {
            key: (value if isinstance(value, bool) else float(value))
            for key, value in asdict(self).items()
        }


def needle_seating(
    gripper: Gripper,
    *,
    input_force_n: float | None = None,
    groove_depth_mm: float | None = None,
) -> list[NeedleSeat]:
    """Seat every needle of ``gripper.needle_diameters`` (in order) and find its jaw angle.

    `input_force_n` (N) defaults to ``gripper.input_force``; `groove_depth_mm` (mm) to the
    derived depth of `groove_geometry` (a stand-in for a future ``gripper.groove_depth``).
    Raises `DesignError` on ``gripper.needle_diameters`` for a needle that cannot be held:
    it lies wholly below the jaw face, or needs more opening than ``max_jaw_angle`` to enter.
    """
    force = gripper.input_force if input_force_n is None else input_force_n
    _check_input_force(force)
    groove = groove_geometry(gripper, groove_depth_mm)
    return [_seat(gripper, groove, dia, force) for dia in gripper.needle_diameters]


def _seat(gripper: Gripper, groove: Groove, diameter_mm: float, input_force_n: float) -> NeedleSeat:
    """One needle: groove contacts, then tangency of the moving jaw's line with its circle."""
    r = 0.5 * diameter_mm
    phi = np.radians(groove.half_angle_deg)
    flank_contact = r / np.tan(phi)
    seated = flank_contact <= groove.flank_length_mm + _SEAT_TOL_MM
    if seated:
        centre_height = r / np.sin(phi)
    else:  # rests on the mouth's two edges, half a width either side of the bisector
        flank_contact = groove.flank_length_mm
        centre_height = groove.depth_mm + np.sqrt(r**2 - (0.5 * groove.width_mm) ** 2)
    c_s, c_n = groove.position_mm, centre_height - groove.depth_mm
    protrusion = c_n + r
    label = f"the {diameter_mm:g} mm needle"
    if protrusion <= 0.0:
        raise DesignError(
            "gripper.needle_diameters",
            f"{label} sinks {-protrusion:.4g} mm below the jaw face in the "
            f"{groove.depth_mm:.4g} mm deep groove; the closed jaw cannot reach it "
            "(use a shallower groove)",
        )
    dist = np.hypot(c_s, c_n)
    if dist <= r:
        raise DesignError(
            "gripper.needle_diameters",
            f"{label} at gripper.groove_position {c_s:g} mm reaches over the jaw pivot",
        )
    # Line n cos ψ = s sin ψ tangent to the circle with the centre below it:
    # c_s sin ψ - c_n cos ψ = r  ->  ψ = atan2(c_n, c_s) + asin(r / |OC|).
    psi_deg = float(np.degrees(np.arctan2(c_n, c_s) + np.arcsin(r / dist)))
    if psi_deg > gripper.max_jaw_angle:
        raise DesignError(
            "gripper.needle_diameters",
            f"{label} needs a {psi_deg:.4g} deg jaw opening to enter; the limit is "
            f"gripper.max_jaw_angle {gripper.max_jaw_angle:g} deg",
        )
    ratio = float(linkage_pose(gripper, psi_deg).force_ratio) * (
        gripper.jaw_length / gripper.groove_position
    )
    return NeedleSeat(
        diameter_mm=float(diameter_mm),
        seated=bool(seated),
        contact_jaw_angle_deg=psi_deg,
        centre_height_mm=float(centre_height),
        flank_contact_mm=float(flank_contact),
        protrusion_mm=float(protrusion),
        jaw_contact_mm=float(np.sqrt(dist**2 - r**2)),
        force_ratio=ratio,
        jaw_force_n=float(input_force_n) * ratio,
    )


# ----------------------------------------------------------------------------------------
# The `gripper` command's report
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GripperReport:
    """Everything `notchtube gripper` prints: lever statics, stroke, needle seats."""

    lever: LeverResult
    """Statics at the report's input force and jaw angle."""
    stroke_mm: float
    """mm pull-rod travel from fully open to closed."""
    groove: Groove
    """The needle groove used for the seats."""
    needles: list[NeedleSeat]
    """One seat per ``gripper.needle_diameters`` entry, in order."""

    def to_dict(self) -> dict:
        """The `gripper --json` keys: `jaw_force_n`, `force_ratio`, `needles` and extras."""
        return {
            **asdict(self.lever),
            "stroke_mm": self.stroke_mm,
            "groove": asdict(self.groove),
            "needles": [seat.to_dict() for seat in self.needles],
        }


def gripper_report(
    gripper: Gripper,
    input_force_n: float | None = None,
    jaw_angle_deg: float | None = None,
    *,
    groove_depth_mm: float | None = None,
) -> GripperReport:
    """Report at `input_force_n` (N, default ``gripper.input_force``) and `jaw_angle_deg`
    (deg, default ``gripper.jaw_angle``); `groove_depth_mm` as in `needle_seating`."""
    force = gripper.input_force if input_force_n is None else input_force_n
    angle = gripper.jaw_angle if jaw_angle_deg is None else jaw_angle_deg
    return GripperReport(
        lever=lever_force(gripper, force, angle),
        stroke_mm=stroke_mm(gripper),
        groove=groove_geometry(gripper, groove_depth_mm),
        needles=needle_seating(gripper, input_force_n=force, groove_depth_mm=groove_depth_mm),
    )


def check_gripper(gripper: Gripper, outer_radius: float) -> list[NeedleSeat]:
    """Every check `gripper_report` makes on the design's own gripper, plus the groove's fit
    in a fixed jaw within the tube's envelope (outer radius r_o, mm); design validation
    calls this so a design that validates always reports and meshes. Returns the seats.

    Raises `DesignError` naming the key: the groove's mouth outside the jaw, a needle that
    cannot be held (`needle_seating`), or a groove deeper than (1 - JAW_FLOOR) r_o.
    """
    seats = needle_seating(gripper)
    groove = groove_geometry(gripper)
    room = (1.0 - JAW_FLOOR) * outer_radius
    if groove.depth_mm > room:
        raise DesignError(
            "gripper.groove_half_angle",
            f"{gripper.groove_half_angle:g} deg makes the V groove for the "
            f"{max(gripper.needle_diameters):g} mm needle {groove.depth_mm:.4g} mm deep; the "
            f"fixed jaw (within the tube's {outer_radius:g} mm radius, {JAW_FLOOR:g} r_o floor "
            f"under the apex) holds at most {room:.4g} mm: use a larger half-angle or a "
            "smaller needle",
        )
    return seats


def _check_jaw_angles(gripper: Gripper, psi_deg: np.ndarray) -> None:
    top = gripper.max_jaw_angle
    angles = np.atleast_1d(psi_deg)
    bad = ~(np.isfinite(angles) & (angles >= 0.0) & (angles <= top))
    if np.any(bad):
        value = angles[bad][0]
        raise DesignError(
            "gripper.jaw_angle",
            f"{value:g} is out of range: must be in [0, max_jaw_angle {top:g}] deg",
        )


def _check_input_force(force_n: float | np.ndarray) -> None:
    forces = np.atleast_1d(np.asarray(force_n, dtype=float))
    bad = ~(np.isfinite(forces) & (forces >= 0.0))
    if np.any(bad):
        raise DesignError(
            "gripper.input_force", f"{forces[bad][0]:g} is out of range: must be >= 0 N"
        )
