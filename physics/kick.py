"""The kick: the 8 genes of eq. (4.5), launch-monitor terms, and the strike
instruction of eq. (4.7).

Frames. The kicker stands behind the ball looking along the initial velocity's
horizontal direction. For a velocity direction f we use the right-handed frame
(f, l, u): l = z x f normalised (the kicker's left), u = f x l (up, tilted back
with the launch angle).

Spin-axis tilt follows the launch-monitor habit (0 deg = pure backspin) with a
sign a coach can read: +90 deg is pure sidespin that curls the ball to the
kicker's left, -90 deg curls it right, +-180 deg is pure topspin (a dipping
kick). The rifle angle is the axis's angle out of the plane normal to the
flight; a single strike cannot produce that part (see `strike`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from physics import launch, limits
from physics.core.layout import N_GENES
from physics.launch import target_bearing_rad  # noqa: F401  (re-exported)

# Thin-shell moment of inertia, I = 2/3 m R^2: a football is a pressurised shell.
SHELL_INERTIA_FACTOR = 2.0 / 3.0


class KickError(ValueError):
    """A kick that cannot be flown, with the offending part named."""


@dataclass(frozen=True)
class Kick:
    """A kick as the paper's design vector, eq. (4.5)."""

    speed_mps: float
    direction: tuple[float, float, float]  # unit vector
    spin_rad_s: float
    axis: tuple[float, float, float]  # unit vector

    @staticmethod
    def from_genes(genes: np.ndarray | list[float] | tuple[float, ...]) -> Kick:
        g = np.asarray(genes, dtype=np.float64)
        if g.shape != (N_GENES,):
            raise KickError(f"a kick has 8 numbers (s,n1,n2,n3,w,a1,a2,a3), got {g.size}")
        if not np.all(np.isfinite(g)):
            raise KickError("a kick's numbers must be finite")
        if g[0] <= 0:
            raise KickError(f"the kick's speed must be positive, got {g[0]}")
        if g[4] < 0:
            raise KickError(f"the kick's spin rate must not be negative, got {g[4]}")
        # Bounded so that no flight overflows (the same limits as the CLI's --kick).
        if g[0] > limits.KICK_MAX_SPEED_MPS:
            raise KickError(f"the kick's speed must be at most {limits.KICK_MAX_SPEED_MPS:g} "
                            f"m/s, got {g[0]:g}")
        if g[4] > limits.KICK_MAX_SPIN_RAD_S:
            raise KickError(f"the kick's spin rate must be at most "
                            f"{limits.KICK_MAX_SPIN_RAD_S:g} rad/s, got {g[4]:g}")
        if np.abs(g[[1, 2, 3, 5, 6, 7]]).max() > limits.KICK_MAX_COMPONENT:
            raise KickError(f"the kick's direction and axis components must be at most "
                            f"{limits.KICK_MAX_COMPONENT:g} in size")
        n = np.linalg.norm(g[1:4])
        a = np.linalg.norm(g[5:8])
        if n == 0:
            raise KickError("the kick's direction (n1, n2, n3) is the zero vector")
        if a == 0:
            raise KickError("the kick's spin axis (a1, a2, a3) is the zero vector")
        # Already-unit vectors are kept as they are, so that normalising is
        # idempotent and a printed kick flies again bit for bit.
        direction = g[1:4] if abs(n - 1.0) <= 1e-15 else g[1:4] / n
        axis = g[5:8] if abs(a - 1.0) <= 1e-15 else g[5:8] / a
        return Kick(
            speed_mps=float(g[0]),
            direction=tuple(float(x) for x in direction),
            spin_rad_s=float(g[4]),
            axis=tuple(float(x) for x in axis),
        )

    def genes(self) -> np.ndarray:
        return np.array([self.speed_mps, *self.direction, self.spin_rad_s, *self.axis])

    @property
    def velocity_mps(self) -> np.ndarray:
        return self.speed_mps * np.asarray(self.direction)

    @property
    def omega_rad_s(self) -> np.ndarray:
        return self.spin_rad_s * np.asarray(self.axis)


def flight_frame(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(f, l, u): forward, the kicker's left, up-ish; see the module docstring."""
    f = np.asarray(direction, dtype=np.float64)
    f = f / np.linalg.norm(f)
    left = np.cross([0.0, 0.0, 1.0], f)
    if np.linalg.norm(left) < 1e-12:  # straight up or down: any horizontal left will do
        left = np.array([0.0, -1.0, 0.0])
    left = left / np.linalg.norm(left)
    up = np.cross(f, left)
    return f, left, up


@dataclass(frozen=True)
class LaunchTerms:
    """A kick in launch-monitor terms."""

    speed_mps: float
    launch_deg: float  # elevation above the horizontal
    azimuth_deg: float  # from the line ball -> target, positive to the kicker's left
    spin_rpm: float
    axis_tilt_deg: float  # 0 backspin, +90 curls left, -90 curls right, 180 topspin
    rifle_deg: float = 0.0  # axis out of the plane normal to the flight

    @property
    def speed_kmh(self) -> float:
        return self.speed_mps * 3.6

    @property
    def spin_rev_s(self) -> float:
        return self.spin_rpm / 60.0


def to_launch_terms(kick: Kick, ball_m, target_m) -> LaunchTerms:
    t = launch.terms_from_genes(kick.genes(), ball_m, target_m)[0]
    return LaunchTerms(*(float(x) for x in t))


def from_launch_terms(terms: LaunchTerms, ball_m, target_m) -> Kick:
    for name in ("speed_mps", "launch_deg", "azimuth_deg", "spin_rpm", "axis_tilt_deg"):
        if not math.isfinite(getattr(terms, name)):
            raise KickError(f"{name} must be finite")
    if terms.speed_mps <= 0:
        raise KickError(f"ball speed must be positive, got {terms.speed_mps}")
    if terms.spin_rpm < 0:
        raise KickError(f"spin rate must not be negative, got {terms.spin_rpm}")
    if not -90.0 < terms.launch_deg < 90.0:
        raise KickError(f"launch angle must lie in (-90, 90) degrees, got {terms.launch_deg}")
    row = np.array([[terms.speed_mps, terms.launch_deg, terms.azimuth_deg, terms.spin_rpm,
                     terms.axis_tilt_deg, terms.rifle_deg]])
    g = launch.genes_from_terms(row, ball_m, target_m)[0]
    axis = g[5:8] / np.linalg.norm(g[5:8])
    return Kick(
        speed_mps=terms.speed_mps,
        direction=tuple(float(x) for x in g[1:4]),
        spin_rad_s=terms.spin_rpm * 2.0 * math.pi / 60.0,
        axis=tuple(float(x) for x in axis),
    )


@dataclass(frozen=True)
class Strike:
    """Where and how to strike the ball, eq. (4.7), for one impulse on a thin shell."""

    contact_offset_m: np.ndarray  # r_cm->p, from the ball's centre to the contact point
    contact_velocity_mps: np.ndarray  # v_p = v_cm + omega x r_cm->p
    left_m: float  # offset of the contact point seen from behind, to the kicker's left
    up_m: float  # offset upwards (perpendicular to the flight)
    rifle_spin_rad_s: float  # spin about the direction of travel, not producible
    instruction: str


def strike(kick: Kick, radius_m: float) -> Strike:
    """The contact point of a single impulse that gives the kick's velocity and spin.

    Assumption (documented in docs/physics.md): the foot delivers one impulse J
    at a point r on the ball's back surface. Then m v = J and I omega = r x J, so
    r x v = (I/m) omega with I = 2/3 m R^2 (thin shell). Only spin normal to v can
    come from such an impulse; we solve for that part, r = v x c / |v|^2 - lambda v
    with c = (2/3) R^2 omega_perp, and choose lambda so that |r| = R on the side
    facing away from the flight.
    """
    v = kick.velocity_mps
    omega = kick.omega_rad_s
    f, left, up = flight_frame(v)
    speed = float(np.linalg.norm(v))
    rifle = float(omega @ f)
    omega_perp = omega - rifle * f
    c = SHELL_INERTIA_FACTOR * radius_m**2 * omega_perp
    r_perp = np.cross(v, c) / speed**2
    off = float(np.linalg.norm(r_perp))
    notes: list[str] = []
    if off > radius_m:
        # More spin than one strike on the surface can give: clamp to the edge.
        r_perp = r_perp * (radius_m / off)
        off = radius_m
        notes.append("this much spin for this speed needs a strike at the very edge of the ball")
    r = r_perp - math.sqrt(max(radius_m**2 - off**2, 0.0)) * f
    v_p = v + np.cross(omega, r)
    left_m = float(r @ left)
    up_m = float(r @ up)
    instruction = describe_contact(left_m, up_m, radius_m)
    spin_total = float(np.linalg.norm(omega))
    if spin_total > 0 and abs(rifle) > 0.05 * spin_total:
        notes.append(
            f"{abs(rifle) * 60 / (2 * math.pi):.0f} rpm of the spin is about the direction of "
            "travel (rifle spin); one strike cannot give it, so this instruction leaves it out"
        )
    if notes:
        instruction += "; " + "; ".join(notes)
    return Strike(r, v_p, left_m, up_m, rifle, instruction)


def describe_contact(left_m: float, up_m: float, radius_m: float) -> str:
    """In words, where to strike the ball, seen from behind it."""
    def part(value_m: float, positive: str, negative: str) -> str:
        cm = abs(value_m) * 100.0
        if cm < 0.5:
            return ""
        return f"{cm:.1f} cm {positive if value_m > 0 else negative}"

    side = part(left_m, "left of centre", "right of centre")
    height = part(up_m, "above centre", "below centre")
    parts = [x for x in (side, height) if x]
    if not parts:
        return "strike through the middle of the ball"
    return "strike the ball " + ", ".join(parts) + " (seen from behind the ball)"
