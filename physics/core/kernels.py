"""Numba kernels of the flight model: forces (section 2), steppers (section 3),
stop events (Remark 6) and the cost (eq. 4.1).

Everything here works on plain floats and float64 arrays. A scenario arrives as
the flat vector described in `physics.core.layout`; a kick as the 8 genes of eq. (4.5).
The batch path (`fly_batch`) and the display path (`fly_trace`) both call
`fly`, so they cannot disagree.
"""

import math

import numba as nb
import numpy as np

from physics.core.layout import (
    AC_CD_SPIN_EXPONENT,
    AC_CD_SPIN_SCALE,
    AC_CD_SUBCRITICAL,
    AC_CD_SUPERCRITICAL,
    AC_CL_EXPONENT,
    AC_CL_SCALE,
    AC_DRAG,
    AC_GRAVITY,
    AC_INV_RE_WIDTH,
    AC_MAGNUS_MEASURED,
    AC_MAGNUS_PAPER,
    AC_MODEL,
    AC_RADIUS,
    AC_RE_CRISIS,
    AC_RE_PER_SPEED,
    AC_SPEED_PER_RE,
    AC_WIND_X,
    AC_WIND_Y,
    AC_WIND_Z,
    AERO,
    AERO_PAPER,
    AIR_DENSITY,
    AIR_VISCOSITY,
    BALL_X,
    BALL_Y,
    BALL_Z,
    CD_SPIN_EXPONENT,
    CD_SPIN_SCALE,
    CD_SUBCRITICAL,
    CD_SUPERCRITICAL,
    CL_EXPONENT,
    CL_SCALE,
    DT,
    END_COST,
    END_EVALS,
    END_ROWS,
    END_T,
    END_VX,
    END_VY,
    END_VZ,
    END_X,
    END_Y,
    END_Z,
    EULER,
    GOAL,
    GOAL_DEPTH,
    GOAL_HEIGHT,
    GOAL_WIDTH,
    GRAVITY,
    GROUND,
    HAS_WALL,
    LINE,
    MASS,
    METHOD,
    NET,
    RADIUS,
    RE_CRISIS,
    RE_CRISIS_WIDTH,
    SPHERE_CONTACT,
    SPIN_DECAY_TAU,
    STOP_AT_LINE,
    T_MAX,
    TARGET_X,
    TARGET_Y,
    TARGET_Z,
    TIMEOUT,
    W1,
    W2,
    WALL,
    WALL_CX,
    WALL_CY,
    WALL_HEIGHT,
    WALL_JUMP_M,
    WALL_JUMP_S,
    WALL_NX,
    WALL_NY,
    WALL_THICKNESS,
    WALL_WIDTH,
    WIND_X,
    WIND_Y,
    WIND_Z,
)

# Fused multiply-adds and reciprocal multiplies ("contract", "arcp") change results
# by about an ulp, far below the 1e-9 m the Euler scheme is held to against an
# independent implementation, and make the step loop about a fifth faster.
JIT = dict(cache=True, nogil=True, error_model="numpy", fastmath={"contract", "arcp", "nsz"})
# Hot helpers are inlined in numba IR: an ordinary call that takes an array
# costs an atomic reference-count update, which dominated the step loop.
HOT = dict(JIT, inline="always")

# Columns of a trace row.
TRACE_COLS = 10  # t, x, y, z, vx, vy, vz, wx, wy, wz

# An `end` row's columns are named in physics.core.layout (END_*): x, y, z, t, cost,
# force evaluations, trace rows, and the velocity where the flight stopped.

# Event ids inside a step.
EV_GROUND, EV_PLANE, EV_WALL, EV_NET = 0, 1, 2, 3


CHOW_EXPONENT = 0.4275


@nb.njit(**HOT)
def power_near(x, a, inv_x0, y0):
    """x**a from a nearby anchor y0 = x0**a, given 1/x0, by the binomial series in
    e = x/x0 - 1.

    Between steps the speed changes by a part in 10^3 or so, where five terms
    are exact to rounding; it is several times cheaper than a libm pow, which
    dominated the step. Far from the anchor (or with none) it falls back to pow.
    """
    if inv_x0 > 0.0:
        e = x * inv_x0 - 1.0
        if abs(e) < 1e-2:
            series = 1.0 + (a - 4.0) / 5.0 * e
            series = 1.0 + (a - 3.0) / 4.0 * e * series
            series = 1.0 + (a - 2.0) / 3.0 * e * series
            series = 1.0 + (a - 1.0) / 2.0 * e * series
            return y0 * (1.0 + a * e * series)
    return x**a


@nb.njit(**HOT)
def chow_band(re):
    """Which piece of Chow's C_D(Re) applies; the pieces meet with a jump at 3e5."""
    return 0 if re <= 3.0e5 else 1


@nb.njit(**HOT)
def drag_band(ac, re):
    """The piece of C_D a step must hold; the measured model is smooth: one piece."""
    if ac[AC_MODEL] != AERO_PAPER:
        return 0
    return chow_band(re)


@nb.njit(**HOT)
def chow_drag_coefficient_anchored(reynolds, inv_re0, pow0, band):
    """Chow's C_D(Re) and Re**0.4275 (the next anchor, 0 outside its piece);
    `inv_re0` and `pow0` are the anchor of `power_near` (0: none).

    `band` -1 picks the piece from Re; 0 or 1 holds the pieces below or above
    the jump at Re = 3e5, so that a higher-order step never straddles it.
    """
    if reynolds <= 0.0:
        return 0.0, 0.0
    if band < 0:
        band = chow_band(reynolds)
    if band == 0:
        if reynolds <= 1.0:
            return 24.0 / reynolds, 0.0
        if reynolds <= 400.0:
            return 24.0 / reynolds**0.646, 0.0
        return 0.5, 0.0
    if reynolds <= 2.0e6:
        pw = power_near(reynolds, CHOW_EXPONENT, inv_re0, pow0)
        return 0.000366 * pw, pw
    return 0.18, 0.0


@nb.njit(**HOT)
def chow_drag_coefficient(reynolds):
    """Chow's piecewise C_D(Re), section 2 (after eq. 2.5)."""
    return chow_drag_coefficient_anchored(reynolds, 0.0, 0.0, -1)[0]


# The measured model. physics/aero.py holds the sources and the same formulas in
# plain Python, physics/ball.py the ball types whose coefficients the kernels read
# from the parameter vector (CD_*, CL_*, RE_CRISIS*), so that changing the ball
# needs no recompilation. Goff & Carre (2010) eqs. (3)-(4) give the form of C_D,
# with the drag crisis in Re; C_L = scale S**exponent of the transverse spin.


@nb.njit(**HOT)
def aero_constants(p):
    """Per-scenario constants of eq. (2.5), so that no step reloads or divides them:
    (Re per m/s, rho A / (2 m), rho A R^2 / m, g, wind x, y, z, m/s per unit Re,
    aero model, R, rho A R / m, Re at the drag crisis' midpoint, 1 / its width in Re,
    and the ball type's C_D below and above the crisis, its spinning-ball C_D scale
    and exponent, its C_L scale and exponent: physics.core.layout's AC_*).

    The crisis is placed by Re, not speed, so that thin air (altitude, heat) moves
    it to a higher speed as it does for a real ball.
    """
    radius = p[RADIUS]
    area = math.pi * radius * radius
    rho = p[AIR_DENSITY]
    return (
        2.0 * radius * rho / p[AIR_VISCOSITY],
        0.5 * rho * area / p[MASS],
        rho * area * radius * radius / p[MASS],
        p[GRAVITY],
        p[WIND_X],
        p[WIND_Y],
        p[WIND_Z],
        p[AIR_VISCOSITY] / (2.0 * radius * rho) if rho > 0.0 else 0.0,
        p[AERO],
        radius,
        rho * area * radius / p[MASS],
        p[RE_CRISIS],
        1.0 / p[RE_CRISIS_WIDTH] if p[RE_CRISIS_WIDTH] > 0.0 else 0.0,
        p[CD_SUBCRITICAL],
        p[CD_SUPERCRITICAL],
        p[CD_SPIN_SCALE],
        p[CD_SPIN_EXPONENT],
        p[CL_SCALE],
        p[CL_EXPONENT],
    )


@nb.njit(**HOT)
def measured_coefficients(ac, reynolds, spin_parameter, inv_s0, pow0):
    """C_D(Re, S) and C_L(S) / (2 S) of the measured model for the ball type in
    `ac`, with S**cd_spin_exponent (the next anchor of `power_near`, 0 when S = 0).

    C_D = (1 - f) cd_sub + f max(cd_super, scale S**exponent), f the supercritical
    share 1 / (1 + exp(-(Re - Re_c) / Re_w)): for the Teamgeist fit at S = 0 this
    is Goff & Carre's eq. (3) exactly, far above the crisis their eq. (4), and it
    is continuous in both. The lift enters eq. (2.3)'s form rho A R (C) omega x
    (v - v^f) as C = C_L / (2 S), because the usual definition is
    F = (1/2) rho C_L A |u|^2.
    """
    # The laminar share 1 - f = e / (1 + e), e = exp((Re_c - Re) / Re_w). Past
    # |z| = 40 it is 0 or 1 to well below an ulp of C_D, and exp is skipped.
    z = (ac[AC_RE_CRISIS] - reynolds) * ac[AC_INV_RE_WIDTH]
    if z > 40.0:
        sub = 1.0
    elif z < -40.0:
        sub = 0.0
    else:
        e = math.exp(z)
        sub = e / (1.0 + e)
    pw = 0.0
    spin_cd = ac[AC_CD_SUPERCRITICAL]
    lift = 0.0
    if spin_parameter > 0.0:
        pw = power_near(spin_parameter, ac[AC_CD_SPIN_EXPONENT], inv_s0, pow0)
        spin_cd = max(ac[AC_CD_SUPERCRITICAL], ac[AC_CD_SPIN_SCALE] * pw)
        b = ac[AC_CL_EXPONENT]
        if b == 0.25:  # the Sheffield fit's exponent: two square roots beat a pow
            q = math.sqrt(math.sqrt(spin_parameter))  # S**0.25
            lift = 0.5 * ac[AC_CL_SCALE] / (q * q * q)  # scale S**0.25 / (2 S)
        else:
            lift = 0.5 * ac[AC_CL_SCALE] * spin_parameter ** (b - 1.0)
    cd = sub * ac[AC_CD_SUBCRITICAL] + (1.0 - sub) * spin_cd
    return cd, lift, pw


@nb.njit(**HOT)
def acceleration_anchored(ac, vx, vy, vz, wx, wy, wz, spin, inv_re0, pow0, band):
    """dv/dt of eq. (2.5): gravity, drag (2.2) and Magnus (2.3) with C_L of (2.4),
    or with the measured model's coefficients.

    `ac` is `aero_constants(p)`, `spin` is |omega|. Returns (ax, ay, az, 1/x,
    x**a) so that the caller can anchor the next call: x = Re, a = 0.4275 for the
    paper's model, x = S (of the transverse spin), a = the ball's cd_spin_exponent
    for the measured one. `band` is as in
    `chow_drag_coefficient_anchored`.
    """
    # Velocity of the air relative to the ball, v^f - v.
    ux = ac[AC_WIND_X] - vx
    uy = ac[AC_WIND_Y] - vy
    uz = ac[AC_WIND_Z] - vz
    speed = math.sqrt(ux * ux + uy * uy + uz * uz)
    ax = 0.0
    ay = 0.0
    az = -ac[AC_GRAVITY]
    inv_anchor = 0.0
    pw = 0.0
    if speed > 0.0:
        inv_speed = 1.0 / speed
        reynolds = ac[AC_RE_PER_SPEED] * speed
        if ac[AC_MODEL] == AERO_PAPER:
            inv_anchor = ac[AC_SPEED_PER_RE] * inv_speed  # 1 / Re
            cd, pw = chow_drag_coefficient_anchored(reynolds, inv_re0, pow0, band)
            # rho C_L A R omega x (v - v^f) / m with C_L = |omega| R / |u|
            c = ac[AC_MAGNUS_PAPER] * spin * inv_speed
        else:
            # S of the transverse spin, the part of omega at right angles to the
            # air's velocity: spin about the direction of travel (rifle spin) turns
            # no air across the ball, so gives no Magnus force (docs/validation.md).
            # omega x u is already the transverse part's; only S and C_L change.
            along = (wx * ux + wy * uy + wz * uz) * inv_speed
            transverse2 = spin * spin - along * along
            spin_t = math.sqrt(transverse2) if transverse2 > 0.0 else 0.0
            # The anchor is on S = R |omega_perp| / |u| here.
            spin_parameter = ac[AC_RADIUS] * spin_t * inv_speed
            inv_anchor = speed / (ac[AC_RADIUS] * spin_t) if spin_t > 0.0 else 0.0  # 1 / S
            cd, lift, pw = measured_coefficients(ac, reynolds, spin_parameter, inv_re0, pow0)
            c = ac[AC_MAGNUS_MEASURED] * lift
        # (1/2) rho C_D |u| u A / m
        k = ac[AC_DRAG] * cd * speed
        ax += k * ux
        ay += k * uy
        az += k * uz
        # omega x (v - v^f) = -(omega x u).
        ax -= c * (wy * uz - wz * uy)
        ay -= c * (wz * ux - wx * uz)
        az -= c * (wx * uy - wy * ux)
    if pw == 0.0:
        inv_anchor = 0.0
    return ax, ay, az, inv_anchor, pw


@nb.njit(**HOT)
def acceleration(p, vx, vy, vz, wx, wy, wz):
    """dv/dt of eq. (2.5), evaluated without an anchor (exact pow)."""
    spin = math.sqrt(wx * wx + wy * wy + wz * wz)
    ax, ay, az, _, _ = acceleration_anchored(
        aero_constants(p), vx, vy, vz, wx, wy, wz, spin,
        0.0, 0.0, -1,
    )
    return ax, ay, az


@nb.njit(**HOT)
def box_signed_distance(qx, qy, qz, hx, hy, hz):
    """Signed distance from a point (in the box's centred frame) to a box of half sizes h."""
    dx = abs(qx) - hx
    dy = abs(qy) - hy
    dz = abs(qz) - hz
    ox = max(dx, 0.0)
    oy = max(dy, 0.0)
    oz = max(dz, 0.0)
    outside = math.sqrt(ox * ox + oy * oy + oz * oz)
    inside = min(max(dx, max(dy, dz)), 0.0)
    return outside + inside


@nb.njit(**HOT)
def wall_top(p, t):
    """Height of the wall's top t seconds after the strike.

    A jumping wall rises and falls as its players' bodies do in flight: a
    parabola in time (constant g), WALL_JUMP_M at its apex, back down after
    WALL_JUMP_S. A standing wall returns WALL_HEIGHT itself, so the box
    scenarios fly bit for bit as before.
    """
    jump = p[WALL_JUMP_M]
    if jump == 0.0:
        return p[WALL_HEIGHT]
    duration = p[WALL_JUMP_S]
    if t <= 0.0 or t >= duration:
        return p[WALL_HEIGHT]
    u = t / duration
    return p[WALL_HEIGHT] + 4.0 * jump * u * (1.0 - u)


@nb.njit(**HOT)
def wall_distance(p, x, y, z):
    """Signed distance from the point to the standing wall's box (negative inside)."""
    return wall_distance_top(p, x, y, z, p[WALL_HEIGHT])


@nb.njit(**HOT)
def wall_distance_top(p, x, y, z, top):
    """Signed distance from the point to the wall's box with its top at `top`.

    The players' bodies rise together in a jump: the whole box is lifted, its
    bottom leaving the grass (a ball can pass under a jumping wall).
    """
    if p[HAS_WALL] == 0.0:
        return 1.0e30
    nx = p[WALL_NX]
    ny = p[WALL_NY]
    dx = x - p[WALL_CX]
    dy = y - p[WALL_CY]
    u = dx * nx + dy * ny
    w = -dx * ny + dy * nx
    half_h = 0.5 * p[WALL_HEIGHT]
    lift = top - p[WALL_HEIGHT]
    return box_signed_distance(
        u, w, z - half_h - lift, 0.5 * p[WALL_THICKNESS], 0.5 * p[WALL_WIDTH], half_h
    )


@nb.njit(**HOT)
def goal_box_distance(p, x, y, z):
    """Signed distance to the goal box x in [-depth, 0], |y| <= w/2, z in [0, h]."""
    half_d = 0.5 * p[GOAL_DEPTH]
    half_h = 0.5 * p[GOAL_HEIGHT]
    return box_signed_distance(x + half_d, y, z - half_h, half_d, 0.5 * p[GOAL_WIDTH], half_h)


@nb.njit(**HOT)
def classify_crossing(p, y, z):
    """Outcome of crossing the plane x = 0 at (y, z): GOAL, NET (the frame), or -1
    (passes by; LINE instead when the scenario asks flights to stop at the line)."""
    half_w = 0.5 * p[GOAL_WIDTH]
    height = p[GOAL_HEIGHT]
    past = LINE if p[STOP_AT_LINE] != 0.0 else -1
    if p[SPHERE_CONTACT] != 0.0:
        r = p[RADIUS]
        if abs(y) <= half_w - r and z <= height - r:
            return GOAL
        if abs(y) < half_w + r and z < height + r:
            return NET  # the ball touches a post or the crossbar
        return past
    if abs(y) <= half_w and 0.0 <= z <= height:
        return GOAL
    return past


@nb.njit(**JIT)
def event_value(p, event, x, y, z, t):
    """Signed event functions at time t; a value <= 0 means the event holds
    (ground: < 0). Only the wall's depends on t (its jump)."""
    contact = p[RADIUS] if p[SPHERE_CONTACT] != 0.0 else 0.0
    if event == EV_GROUND:
        return z - contact
    if event == EV_PLANE:
        return x
    if event == EV_WALL:
        return wall_distance_top(p, x, y, z, wall_top(p, t)) - contact
    # Net: inside the (inflated) goal box and already behind the line.
    return max(goal_box_distance(p, x, y, z) - contact, x)


@nb.njit(**JIT)
def holds(event, value, previous):
    if event == EV_GROUND:
        return value < 0.0
    if event == EV_PLANE:
        return previous > 0.0 and value <= 0.0
    return value <= 0.0


@nb.njit(**JIT)
def hermite(s, h, x0, v0, x1, v1):
    """Cubic Hermite interpolant on one step, s in [0, 1]."""
    s2 = s * s
    s3 = s2 * s
    return (
        (2 * s3 - 3 * s2 + 1) * x0
        + (s3 - 2 * s2 + s) * h * v0
        + (-2 * s3 + 3 * s2) * x1
        + (s3 - s2) * h * v1
    )


@nb.njit(**JIT)
def hermite_rate(s, h, x0, v0, x1, v1):
    s2 = s * s
    return (
        (6 * s2 - 6 * s) * x0 / h
        + (3 * s2 - 4 * s + 1) * v0
        + (-6 * s2 + 6 * s) * x1 / h
        + (3 * s2 - 2 * s) * v1
    )


@nb.njit(**JIT)
def step_position(s, h, r0, v0, r1, v1):
    return (
        hermite(s, h, r0[0], v0[0], r1[0], v1[0]),
        hermite(s, h, r0[1], v0[1], r1[1], v1[1]),
        hermite(s, h, r0[2], v0[2], r1[2], v1[2]),
    )


@nb.njit(**JIT)
def bisect_event(p, event, sa, sb, t0, h, r0, v0, r1, v1):
    """Root of one event function on the Hermite curve of the step from t0,
    bracketed by [sa, sb]."""
    for _ in range(40):
        sm = 0.5 * (sa + sb)
        x, y, z = step_position(sm, h, r0, v0, r1, v1)
        # The bracket's start lies on the pitch side, so "previous" is positive.
        if holds(event, event_value(p, event, x, y, z, t0 + sm * h), 1.0):
            sb = sm
        else:
            sa = sm
    return sb


@nb.njit(**HOT)
def near_box(p, x, y, z, margin):
    """Whether a point may be within `margin` of the wall or the goal box (cheap bound)."""
    if x < margin and abs(y) < 0.5 * p[GOAL_WIDTH] + margin and z < p[GOAL_HEIGHT] + margin:
        if x > -p[GOAL_DEPTH] - margin:
            return True
    if p[HAS_WALL] == 0.0 or z > p[WALL_HEIGHT] + p[WALL_JUMP_M] + margin:
        return False
    dx = x - p[WALL_CX]
    dy = y - p[WALL_CY]
    u = dx * p[WALL_NX] + dy * p[WALL_NY]
    w = -dx * p[WALL_NY] + dy * p[WALL_NX]
    return abs(u) < 0.5 * p[WALL_THICKNESS] + margin and abs(w) < 0.5 * p[WALL_WIDTH] + margin


@nb.njit(**JIT)
def locate_in_step(p, t0, h, r0, v0, r1, v1, plane_passed, prev):
    """First stop event inside one higher-order step, from t0 to t0 + h.

    Returns (s, outcome, plane_passed), s in (0, 1] or -1 when no stop occurs.
    Near the wall or the goal box the step is sub-sampled on the Hermite curve,
    so that a ball clipping a corner between two step ends is not missed.
    `prev` is scratch space for four event values.
    """
    contact = p[RADIUS] if p[SPHERE_CONTACT] != 0.0 else 0.0
    chord = abs(r1[0] - r0[0]) + abs(r1[1] - r0[1]) + abs(r1[2] - r0[2])
    margin = chord + contact + 1e-6
    n_sub = 1
    if near_box(p, r0[0], r0[1], r0[2], margin) or near_box(p, r1[0], r1[1], r1[2], margin):
        n_sub = 8
    for ev in range(4):
        prev[ev] = event_value(p, ev, r0[0], r0[1], r0[2], t0)
    s_prev = 0.0
    for k in range(1, n_sub + 1):
        s = k / n_sub
        x, y, z = step_position(s, h, r0, v0, r1, v1)
        best_s = 2.0
        best_outcome = -1
        for ev in range(4):
            if ev == EV_PLANE and plane_passed:
                continue
            val = event_value(p, ev, x, y, z, t0 + s * h)
            if holds(ev, val, prev[ev]):
                se = bisect_event(p, ev, s_prev, s, t0, h, r0, v0, r1, v1)
                if ev == EV_PLANE:
                    cx, cy, cz = step_position(se, h, r0, v0, r1, v1)
                    outcome = classify_crossing(p, cy, cz)
                    if outcome < 0:
                        plane_passed = True
                        prev[ev] = val
                        continue
                elif ev == EV_GROUND:
                    outcome = GROUND
                elif ev == EV_WALL:
                    outcome = WALL
                else:
                    outcome = NET
                if se < best_s:
                    best_s = se
                    best_outcome = outcome
            prev[ev] = val
        if best_outcome >= 0:
            return best_s, best_outcome, plane_passed
        s_prev = s
    return -1.0, -1, plane_passed


@nb.njit(**HOT)
def wall_hit(p, x, y, z, contact, top):
    """Whether the ball touches the wall (its top at `top`); cheap rejects first."""
    if p[HAS_WALL] == 0.0 or z > top + contact:
        return False
    dx = x - p[WALL_CX]
    dy = y - p[WALL_CY]
    u = dx * p[WALL_NX] + dy * p[WALL_NY]
    if abs(u) > 0.5 * p[WALL_THICKNESS] + contact:
        return False
    w = -dx * p[WALL_NY] + dy * p[WALL_NX]
    if abs(w) > 0.5 * p[WALL_WIDTH] + contact:
        return False
    if contact == 0.0:
        return z >= top - p[WALL_HEIGHT]
    return wall_distance_top(p, x, y, z, top) <= contact


@nb.njit(**HOT)
def euler_stop(p, x_prev, x, y, z, contact, top):
    """Remark 6 tested on the state at the end of an explicit Euler step (or -1);
    `top` is the wall's top at that time."""
    # One predictable branch for the common case: with lanes in lockstep, a
    # chain of data-dependent branches mispredicts and stalls every lane.
    dx = x - p[WALL_CX]
    dy = y - p[WALL_CY]
    u = abs(dx * p[WALL_NX] + dy * p[WALL_NY]) - 0.5 * p[WALL_THICKNESS]
    w = abs(dy * p[WALL_NX] - dx * p[WALL_NY]) - 0.5 * p[WALL_WIDTH]
    near_wall = (
        (p[HAS_WALL] != 0.0) & (u <= contact) & (w <= contact)
        & (z <= top + contact)
    )
    if not ((z < contact) | near_wall | (x <= 0.0)):
        return -1
    if z - contact < 0.0:
        return GROUND
    if wall_hit(p, x, y, z, contact, top):
        return WALL
    if x <= 0.0:
        if x_prev > 0.0:
            outcome = classify_crossing(p, y, z)
            if outcome >= 0:
                return outcome
        if goal_box_distance(p, x, y, z) <= contact:
            return NET
    return -1


# Columns of the per-lane state: r (3), v (3), omega at the kick (3), the last
# Reynolds number with its power (the anchor of `power_near`), |omega| at the kick.
# K holds the four RK4 stages (12 columns).
# BAND is the piece of C_D held over the current step, FORCE the piece the next
# step must hold after a step was cut at the jump (-1: none).
S_RX, S_RY, S_RZ, S_VX, S_VY, S_VZ, S_WX, S_WY, S_WZ = range(9)
S_RE, S_POW, S_SPIN, S_BAND, S_FORCE, S_K = 9, 10, 11, 12, 13, 14
S_COLS = 26


@nb.njit(**JIT)
def record(trace, row, t, s, j, f):
    """Write lane j's state (spin scaled by the decay factor f) to a trace row."""
    if row < trace.shape[0]:
        trace[row, 0] = t
        for i in range(6):
            trace[row, 1 + i] = s[j, S_RX + i]
        for i in range(3):
            trace[row, 7 + i] = s[j, S_WX + i] * f


@nb.njit(**HOT)
def spin_factor(t, tau):
    return math.exp(-t / tau) if tau > 0.0 else 1.0




@nb.njit(**JIT)
def start_lane(p, genes, s, j):
    """Eq. (4.5): speed, direction, spin rate, spin axis; directions normalised.

    Returns False for a zero direction, or a zero axis with non-zero spin.
    """
    n = math.sqrt(genes[1] ** 2 + genes[2] ** 2 + genes[3] ** 2)
    a = math.sqrt(genes[5] ** 2 + genes[6] ** 2 + genes[7] ** 2)
    s[j, S_RX] = p[BALL_X]
    s[j, S_RY] = p[BALL_Y]
    s[j, S_RZ] = p[BALL_Z]
    ok = n > 0.0 and (a > 0.0 or genes[4] == 0.0)
    s[j, S_RE] = 0.0
    s[j, S_POW] = 0.0
    s[j, S_SPIN] = abs(genes[4]) if ok and a > 0.0 else 0.0
    s[j, S_BAND] = -1.0
    s[j, S_FORCE] = -1.0
    for i in range(3):
        s[j, S_VX + i] = genes[0] * genes[1 + i] / n if ok else 0.0
        s[j, S_WX + i] = genes[4] * genes[5 + i] / a if ok and a > 0.0 else 0.0
    return ok


@nb.njit(**JIT)
def finish_lane(p, s, j, t, outcome, evals, rows, end):
    """Fill an `end` row and the cost of eq. (4.1)."""
    gamma = 0.0 if outcome == GOAL else 1.0
    miss = math.sqrt(
        (s[j, S_RX] - p[TARGET_X]) ** 2
        + (s[j, S_RY] - p[TARGET_Y]) ** 2
        + (s[j, S_RZ] - p[TARGET_Z]) ** 2
    )
    end[END_X] = s[j, S_RX]
    end[END_Y] = s[j, S_RY]
    end[END_Z] = s[j, S_RZ]
    end[END_T] = t
    end[END_COST] = p[W1] * miss / p[RADIUS] + p[W2] * gamma
    end[END_EVALS] = evals
    end[END_ROWS] = rows
    # The velocity where it stopped: the keeper's save (physics/keeper.py) looks
    # back from the goal line along it.
    end[END_VX] = s[j, S_VX]
    end[END_VY] = s[j, S_VY]
    end[END_VZ] = s[j, S_VZ]


@nb.njit(**HOT)
def euler_lane_step(p, ac, s, j, dt, f, contact, t1):
    """One step of eqs. (3.1)-(3.2): r and v both advance from the step's start state."""
    ax, ay, az, s[j, S_RE], s[j, S_POW] = acceleration_anchored(
        ac, s[j, S_VX], s[j, S_VY], s[j, S_VZ], s[j, S_WX] * f, s[j, S_WY] * f, s[j, S_WZ] * f,
        s[j, S_SPIN] * f, s[j, S_RE], s[j, S_POW], -1,
    )
    x_prev = s[j, S_RX]
    s[j, S_RX] += dt * s[j, S_VX]
    s[j, S_RY] += dt * s[j, S_VY]
    s[j, S_RZ] += dt * s[j, S_VZ]
    s[j, S_VX] += dt * ax
    s[j, S_VY] += dt * ay
    s[j, S_VZ] += dt * az
    return euler_stop(p, x_prev, s[j, S_RX], s[j, S_RY], s[j, S_RZ], contact, wall_top(p, t1))


@nb.njit(**HOT)
def rk4_stage(ac, s, j, stage, h, f):
    """Stage `stage` (1-4) of classic RK4 for lane j, stored in its K columns.

    The lanes are swept stage by stage, so that each sweep holds independent
    evaluations the CPU can overlap; stage by stage within one lane, each
    evaluation would wait on the previous one.
    """
    vx = s[j, S_VX]
    vy = s[j, S_VY]
    vz = s[j, S_VZ]
    if stage > 1:
        c = h if stage == 4 else 0.5 * h
        prev = S_K + 3 * (stage - 2)
        vx += c * s[j, prev]
        vy += c * s[j, prev + 1]
        vz += c * s[j, prev + 2]
    # Every stage anchors Re**0.4275 on the step's first stage; they stay near it.
    re0 = s[j, S_RE]
    pw0 = s[j, S_POW]
    if stage == 1:
        # The step's piece of C_D: held over all stages (see drag_jump_fraction).
        if s[j, S_FORCE] >= 0.0:
            s[j, S_BAND] = s[j, S_FORCE]
        else:
            ux = ac[AC_WIND_X] - vx
            uy = ac[AC_WIND_Y] - vy
            uz = ac[AC_WIND_Z] - vz
            speed = math.sqrt(ux * ux + uy * uy + uz * uz)
            s[j, S_BAND] = drag_band(ac, ac[AC_RE_PER_SPEED] * speed)
    band = int(s[j, S_BAND])
    ax, ay, az, re, pw = acceleration_anchored(
        ac, vx, vy, vz, s[j, S_WX] * f, s[j, S_WY] * f, s[j, S_WZ] * f, s[j, S_SPIN] * f,
        re0, pw0, band,
    )
    if stage == 1:
        s[j, S_RE] = re
        s[j, S_POW] = pw
    col = S_K + 3 * (stage - 1)
    s[j, col] = ax
    s[j, col + 1] = ay
    s[j, col + 2] = az


RK4_C = (0.0, 0.0, 0.5, 0.5, 1.0)  # stage times as fractions of the step (index 1-4)


@nb.njit(**HOT)
def drag_jump_fraction(ac, s, j, h):
    """If lane j's step (its stages computed) carries the relative speed across
    C_D's jump, the fraction of the step at which it does (else 0).

    The speed along the step comes from the cubic Hermite velocity, which needs
    no more force evaluations; RK4 across a jump in the force would drop to
    first order.
    """
    k1 = S_K
    k4 = S_K + 9
    v0x, v0y, v0z = s[j, S_VX], s[j, S_VY], s[j, S_VZ]
    v1x = v0x + h * (s[j, k1] + 2.0 * s[j, k1 + 3] + 2.0 * s[j, k1 + 6] + s[j, k4]) / 6.0
    v1y = v0y + h * (s[j, k1 + 1] + 2.0 * s[j, k1 + 4] + 2.0 * s[j, k1 + 7] + s[j, k4 + 1]) / 6.0
    v1z = v0z + h * (s[j, k1 + 2] + 2.0 * s[j, k1 + 5] + 2.0 * s[j, k1 + 8] + s[j, k4 + 2]) / 6.0
    u1 = math.sqrt(
        (ac[AC_WIND_X] - v1x) ** 2 + (ac[AC_WIND_Y] - v1y) ** 2 + (ac[AC_WIND_Z] - v1z) ** 2
    )
    re1 = ac[AC_RE_PER_SPEED] * u1
    band0 = int(s[j, S_BAND])
    if band0 == drag_band(ac, re1):
        return 0.0
    # Acceleration at the step's end, from the last stage (exact up to O(h^4)).
    a1x, a1y, a1z = s[j, k4], s[j, k4 + 1], s[j, k4 + 2]
    lo = 0.0
    hi = 1.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        ux = ac[AC_WIND_X] - hermite(mid, h, v0x, s[j, k1], v1x, a1x)
        uy = ac[AC_WIND_Y] - hermite(mid, h, v0y, s[j, k1 + 1], v1y, a1y)
        uz = ac[AC_WIND_Z] - hermite(mid, h, v0z, s[j, k1 + 2], v1z, a1z)
        if drag_band(ac, ac[AC_RE_PER_SPEED] * math.sqrt(ux * ux + uy * uy + uz * uz)) == band0:
            lo = mid
        else:
            hi = mid
    # A jump met at the very start of the step has been dealt with already.
    return hi if hi > 1e-9 else 0.0


@nb.njit(**HOT)
def rk4_finish(p, s, j, t0, h, plane_passed, scratch):
    """Combine the stages of lane j, and locate a stop inside the step.

    Returns (outcome or -1, fraction of the step taken, plane_passed).
    """
    k1 = S_K
    k2 = S_K + 3
    k3 = S_K + 6
    k4 = S_K + 9
    r0 = (s[j, S_RX], s[j, S_RY], s[j, S_RZ])
    v0 = (s[j, S_VX], s[j, S_VY], s[j, S_VZ])
    # r' = v, so the position stages follow from the velocity stages.
    r1 = (
        r0[0] + h * (v0[0] + h * (s[j, k1] + s[j, k2] + s[j, k3]) / 6.0),
        r0[1] + h * (v0[1] + h * (s[j, k1 + 1] + s[j, k2 + 1] + s[j, k3 + 1]) / 6.0),
        r0[2] + h * (v0[2] + h * (s[j, k1 + 2] + s[j, k2 + 2] + s[j, k3 + 2]) / 6.0),
    )
    v1 = (
        v0[0] + h * (s[j, k1] + 2.0 * s[j, k2] + 2.0 * s[j, k3] + s[j, k4]) / 6.0,
        v0[1] + h * (s[j, k1 + 1] + 2.0 * s[j, k2 + 1] + 2.0 * s[j, k3 + 1] + s[j, k4 + 1]) / 6.0,
        v0[2] + h * (s[j, k1 + 2] + 2.0 * s[j, k2 + 2] + 2.0 * s[j, k3 + 2] + s[j, k4 + 2]) / 6.0,
    )
    contact = p[RADIUS] if p[SPHERE_CONTACT] != 0.0 else 0.0
    margin = abs(r1[0] - r0[0]) + abs(r1[1] - r0[1]) + abs(r1[2] - r0[2]) + contact + 1e-6
    if (
        r1[2] - contact >= 0.0
        and not (r0[0] > 0.0 and r1[0] <= 0.0 and not plane_passed)
        and not near_box(p, r0[0], r0[1], r0[2], margin)
        and not near_box(p, r1[0], r1[1], r1[2], margin)
    ):
        frac, stop = 1.0, -1  # far from every stop: the common case, kept inline
    else:
        frac, stop, plane_passed = locate_in_step(
            p, t0, h, r0, v0, r1, v1, plane_passed, scratch
        )
    if stop >= 0:
        for i in range(3):
            s[j, S_RX + i] = hermite(frac, h, r0[i], v0[i], r1[i], v1[i])
            s[j, S_VX + i] = hermite_rate(frac, h, r0[i], v0[i], r1[i], v1[i])
    else:
        frac = 1.0
        for i in range(3):
            s[j, S_RX + i] = r1[i]
            s[j, S_VX + i] = v1[i]
    return stop, frac, plane_passed


# Kicks flown in lockstep by one thread: independent dependency chains that the
# CPU overlaps, where one kick at a time would wait on each step's latency.
LANES = 8


@nb.njit(**JIT)
def fly_lanes(p, genes, first, count, trace, ends, outcomes):
    """Fly kicks first..first+count-1 of `genes` in lockstep.

    Fills ends[i] ([x, y, z, t, cost, force evaluations, trace rows]) and
    outcomes[i]. When `trace` has rows, the first kick's state at the kick and
    after every step is written there (the display path).
    """
    s = np.empty((count, S_COLS))
    active = np.zeros(count, dtype=np.bool_)
    passed = np.zeros(count, dtype=np.bool_)
    t_end = np.zeros(count)
    evals = np.zeros(count, dtype=np.int64)
    scratch = np.empty(4)
    n_active = 0
    for j in range(count):
        if start_lane(p, genes[first + j], s, j):
            active[j] = True
            n_active += 1
        else:
            outcomes[first + j] = GROUND
    record(trace, 0, 0.0, s, 0, 1.0)
    rows = 1
    dt = p[DT]
    t_max = p[T_MAX]
    tau = p[SPIN_DECAY_TAU]
    contact = p[RADIUS] if p[SPHERE_CONTACT] != 0.0 else 0.0
    euler = p[METHOD] == EULER
    ac = aero_constants(p)
    n_steps = int(math.ceil(t_max / dt - 1e-9)) if euler else 0
    for k in range(1, n_steps + 1):
        if n_active == 0:
            break
        t0 = (k - 1) * dt
        t1 = k * dt
        f = spin_factor(t0, tau)
        for j in range(count):
            if active[j]:
                stop = euler_lane_step(p, ac, s, j, dt, f, contact, t1)
                evals[j] += 1
                t_end[j] = t1
                if stop >= 0:
                    active[j] = False
                    n_active -= 1
                    outcomes[first + j] = stop
        if trace.shape[0] > 0 and (active[0] or t_end[0] > t0):
            record(trace, rows, t_end[0], s, 0, spin_factor(t_end[0], tau))
            rows += 1
    # Higher-order steps: each lane keeps its own clock, since a step that meets a
    # jump of C_D (Chow's drag crisis) is cut short to end on it.
    while not euler and n_active > 0:
        for stage in range(1, 5):
            for j in range(count):
                if active[j]:
                    h = min(dt, t_max - t_end[j])
                    rk4_stage(ac, s, j, stage, h, spin_factor(t_end[j] + RK4_C[stage] * h, tau))
        for j in range(count):
            if not active[j]:
                continue
            h = min(dt, t_max - t_end[j])
            evals[j] += 4
            cut = drag_jump_fraction(ac, s, j, h)
            s[j, S_FORCE] = -1.0
            if cut > 0.0:
                # Redo the step up to the jump on this side of it; the next
                # step holds the other side's piece from its start.
                h *= cut
                s[j, S_FORCE] = s[j, S_BAND]
                for stage in range(1, 5):
                    rk4_stage(
                        ac, s, j, stage, h, spin_factor(t_end[j] + RK4_C[stage] * h, tau)
                    )
                s[j, S_FORCE] = 1.0 - s[j, S_BAND]
                evals[j] += 4
            stop, frac, passed[j] = rk4_finish(p, s, j, t_end[j], h, passed[j], scratch)
            t_end[j] += frac * h
            if stop >= 0:
                active[j] = False
                n_active -= 1
                outcomes[first + j] = stop
            elif t_end[j] >= t_max - 1e-12:
                active[j] = False
                n_active -= 1
                outcomes[first + j] = TIMEOUT
            if j == 0 and trace.shape[0] > 0:
                record(trace, rows, t_end[0], s, 0, spin_factor(t_end[0], tau))
                rows += 1
    for j in range(count):
        if active[j]:
            outcomes[first + j] = TIMEOUT  # Euler's last step
        finish_lane(
            p, s, j, t_end[j], outcomes[first + j], evals[j], min(rows, trace.shape[0]),
            ends[first + j],
        )


@nb.njit(parallel=True, **JIT)
def fly_batch(p, genes, costs, outcomes, ends, n_threads):
    """Fly a population (n, 8) of kicks, in parallel over groups of LANES kicks.

    Fills costs (n,), outcomes (n,) and ends (n, END_COLS). `n_threads` is
    numba's thread count (an argument, so that the cached code does not freeze it).
    """
    n = genes.shape[0]
    # Small populations (a solver's generation) are split evenly over the
    # threads rather than into full groups, which would leave a core idle.
    size = min(LANES, max(1, (n + n_threads - 1) // n_threads))
    n_groups = (n + size - 1) // size
    empty = np.empty((0, TRACE_COLS))
    for g in nb.prange(n_groups):
        first = g * size
        count = min(size, n - first)
        fly_lanes(p, genes, first, count, empty, ends, outcomes)
    for i in range(n):
        costs[i] = ends[i, END_COST]


@nb.njit(**JIT)
def fly_one(p, genes, trace, end):
    """Fly one kick through the same kernel, recording its trajectory; returns the outcome."""
    g = genes.reshape((1, genes.shape[0]))
    outcomes = np.empty(1, dtype=np.int64)
    ends = end.reshape((1, end.shape[0]))
    # first = 0 and count = 1 as int64 values, not the literals 0 and 1: numba types
    # literal arguments as Literal[int], which compiled a second copy of fly_lanes
    # (about 30 s of a fresh install's first start, issue 19) beside fly_batch's.
    one = g.shape[0]
    fly_lanes(p, g, one - 1, one, trace, ends, outcomes)
    return outcomes[0]


def trace_capacity(p: np.ndarray) -> int:
    """Rows a trace buffer needs for the scenario's horizon: one per step, plus the
    start and the extra steps cut short at C_D's jump (one per crossing of it)."""
    return int(math.ceil(p[T_MAX] / p[DT])) + 16
