"""Per-notch torsion model and stress coefficients at the check points (docs/model.md §7).

How one notch section carries the transverse load's torque (bilateral: guided beams;
unilateral: open arc) and the stress per unit load at section points; no poses, no cache.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from notchtube.solvers.sections import NotchSection

CORNERS = ("A", "B", "C", "D")

TORSION_MODELS = {
    "bilateral": "guided beams (docs/model.md §7): the two beams carry the torque as opposite "
    "forces T/(2 ȳ_b), each fixed at one ring and guided at the other (end moments P h/2), "
    "i.e. restrained warping with Γ = 2 I_y,b ȳ_b²",
    "unilateral": "thin-walled open arc (Vlasov): restrained warping (bimoment T_w h/2, "
    "σ = B ω/Γ) in parallel with Saint-Venant torsion (τ = T_sv t/J), torque taken about "
    "the spine's shear centre, mid-wall radius and arc half-angle",
}


# ----------------------------------------------------------------------------------------
# Per-notch constants: torsion model and stress coefficients at section points
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TorsionModel:
    """How one notch carries torsion (bilateral: guided beams; unilateral: open arc)."""

    shear_centre_x: float
    """mm, x of the shear centre in tube-axis coordinates (0 bilateral, < 0 for a spine)."""
    warping_constant: float
    """Γ, mm^6 (bilateral 2 I_y,b ȳ_b²)."""
    torsion_constant: float
    """J, mm^4 of Saint-Venant torsion (0 for bilateral: < 1 % of the stiffness, omitted)."""
    warping_stiffness: float
    """12 E Γ / h^3, N·mm/rad (bilateral: k_t = 24 E I_y,b ȳ_b² / h^3)."""
    saint_venant_stiffness: float
    """G J / h, N·mm/rad."""
    mean_radius: float
    """r_m, mm: mid-wall radius (thin-walled arc)."""
    arc_half_angle: float
    """β, rad: half-angle of the spine arc at r_m (bilateral: the beam half-angle α)."""

    @property
    def stiffness(self) -> float:
        """k_t = warping + Saint-Venant stiffness, N·mm/rad."""
        return self.warping_stiffness + self.saint_venant_stiffness

    @property
    def warping_share(self) -> float:
        """Fraction of the torque carried by restrained warping (1 for bilateral)."""
        return self.warping_stiffness / self.stiffness


def torsion_model(section: NotchSection, width: float, youngs: float, shear: float) -> TorsionModel:
    """Torsion model of a notch section of width h (mm) for moduli E, G (MPa)."""
    r_o, r_i = section.outer_radius, section.inner_radius
    r_m = 0.5 * (r_o + r_i)
    if section.pattern == "bilateral":
        gamma = 2.0 * section.beam_i_soft * section.beam_centroid**2
        return TorsionModel(
            0.0, gamma, 0.0, 12.0 * youngs * gamma / width**3, 0.0, r_m, section.half_angle
        )
    t = r_o - r_i
    if section.walls == "radial":
        beta = section.half_angle
    else:  # chord cut at x = -(g - r_o): the arc's half-angle at the mid-wall radius
        beta = math.acos(min(1.0, max(-1.0, (section.depth - r_o) / r_m)))
    s, c = math.sin(beta), math.cos(beta)
    e = 2.0 * r_m * (s - beta * c) / (beta - s * c)
    gamma = 2.0 * t * r_m**5 / 3.0 * (beta**3 - 6.0 * (s - beta * c) ** 2 / (beta - s * c))
    j_sv = 2.0 * beta * r_m * t**3 / 3.0
    return TorsionModel(
        -e, gamma, j_sv, 12.0 * youngs * gamma / width**3, shear * j_sv / width, r_m, beta
    )


class StressCoefficients(NamedTuple):
    """Stress per unit load at section points: σ_z = warp T + bend M_x, τ from shear_t T
    and shear_v V (added as magnitudes when `collinear`, in quadrature otherwise)."""

    warp: np.ndarray
    """MPa per N·mm of torque about the shear centre."""
    bend: np.ndarray
    """MPa per N·mm of transverse bending moment M_x."""
    shear_t: np.ndarray
    """MPa per N·mm of torque (magnitude)."""
    shear_v: np.ndarray
    """MPa per N of transverse shear force (magnitude)."""
    collinear: bool


def stress_coefficients(
    section: NotchSection, width: float, torsion: TorsionModel, points: np.ndarray, along: Any
) -> StressCoefficients:
    """Stress coefficients at (K, 2) points (x, y) mm of a section; `along` in [-1, 1] is the
    position along the notch (+1 distal face, -1 proximal face: the warping moment is linear
    along the beams and peaks at both faces with opposite signs). Signs are those of a load
    along +y with the jaw on the +x side (T > 0); von Mises does not depend on them."""
    x, y = points[:, 0], points[:, 1]
    along = np.asarray(along, dtype=float)
    bend = -y / section.i_transverse  # F_t along +y compresses the +y side
    if section.pattern == "bilateral":
        a_b, y_b = section.beam_area, section.beam_centroid
        side = np.where(y < 0.0, -1.0, 1.0)
        # +y beam, T > 0: its distal end moves towards -x, so its +x fibre is in tension at
        # the proximal face and in compression at the distal face (fixed-guided beam).
        warp = -along * width * side * x / (4.0 * section.beam_i_soft * y_b)
        if section.walls == "radial":
            xi = np.arctan2(x, np.abs(y)) / section.half_angle
        else:
            xi = x / (section.outer_radius - section.depth)
        profile = 1.5 - 0.5 * np.clip(xi, -1.0, 1.0) ** 2  # 1 at the corners, 1.5 mid-plane
        shear_t = profile / (2.0 * y_b * a_b)
        shear_v = np.full_like(x, 1.0 / (2.0 * a_b))
        return StressCoefficients(warp, bend, shear_t, shear_v, False)
    r_m, beta, gamma = torsion.mean_radius, torsion.arc_half_angle, torsion.warping_constant
    e = -torsion.shear_centre_x
    psi = np.clip(np.arctan2(y, -x), -beta, beta)
    omega = r_m * (r_m * psi - e * np.sin(psi))
    share = torsion.warping_share
    warp = -along * share * width * omega / (2.0 * gamma)
    # warping shear flow / t = T_w S_w / Gamma with S_w / t = int omega ds = r_m int omega dpsi
    tau_w = r_m**2 * (0.5 * r_m * (beta**2 - psi**2) - e * (np.cos(psi) - math.cos(beta))) / gamma
    tau_sv = 2.0 * np.abs(np.hypot(x, y) - r_m) / torsion.torsion_constant
    shear_t = share * np.abs(tau_w) + (1.0 - share) * tau_sv
    shear_v = r_m**2 * (np.cos(psi) - math.cos(beta)) / section.i_transverse
    return StressCoefficients(warp, bend, shear_t, shear_v, True)


def check_points(section: NotchSection) -> tuple[np.ndarray, tuple[str, ...], tuple[str, ...]]:
    """Check points (Q, 2) mm with their labels and beams: the corners A-D of each beam and
    the mid-plane of each beam at the outer and inner radius."""
    r_o, r_i = section.outer_radius, section.inner_radius
    if section.pattern == "bilateral":
        mids = np.array([(0.0, r_o), (0.0, r_i), (0.0, -r_o), (0.0, -r_i)])
        points = np.vstack([section.corners, mids])
        labels = (*CORNERS, *CORNERS, *(("mid-plane",) * 4))
        beams = ("+y",) * 4 + ("-y",) * 4 + ("+y", "+y", "-y", "-y")
        return points, labels, beams
    points = np.vstack([section.corners[:4], [(-r_o, 0.0), (-r_i, 0.0)]])
    return points, (*CORNERS, "mid-plane", "mid-plane"), ("spine",) * 6
