"""Index layout of the flat parameter vector the numba kernels read.

The kernels take a scenario as one float64 array rather than globals, because
`cache=True` would freeze globals into the compiled code. These indices are
fixed for the life of the program, so freezing them is harmless.
"""

from enum import IntEnum

BALL_X, BALL_Y, BALL_Z = 0, 1, 2
RADIUS = 3
MASS = 4
TARGET_X, TARGET_Y, TARGET_Z = 5, 6, 7
GOAL_WIDTH = 8
GOAL_HEIGHT = 9
GOAL_DEPTH = 10
HAS_WALL = 11
WALL_CX, WALL_CY = 12, 13
WALL_WIDTH = 14
WALL_THICKNESS = 15
WALL_HEIGHT = 16
WALL_NORMAL_RAD = 17
AIR_DENSITY = 18
AIR_VISCOSITY = 19
WIND_X, WIND_Y, WIND_Z = 20, 21, 22
GRAVITY = 23
SPHERE_CONTACT = 24
METHOD = 25
DT = 26
T_MAX = 27
W1 = 28
W2 = 29
AERO = 30
SPIN_DECAY_TAU = 31
WALL_NX, WALL_NY = 32, 33  # cos and sin of WALL_NORMAL_RAD, so no step computes them
RE_CRISIS = 34  # measured model: Re at the drag crisis' midpoint (physics/aero.py)
RE_CRISIS_WIDTH = 35  # and its width in Re
STOP_AT_LINE = 36  # 1: every flight stops where it crosses the goal line (robustness runs)
WALL_JUMP_M = 37  # how far the wall's top rises at the height of its jump (0: a standing wall)
WALL_JUMP_S = 38  # how long the jump lasts, from the strike back to the ground
# The ball type of the measured model (physics/ball.py); the paper's model ignores them.
CD_SUBCRITICAL = 39  # C_D below the drag crisis
CD_SUPERCRITICAL = 40  # C_D above it, without spin
CD_SPIN_SCALE = 41  # spinning, above the crisis: C_D = scale S**exponent
CD_SPIN_EXPONENT = 42
CL_SCALE = 43  # C_L = scale S**exponent, S of the transverse spin
CL_EXPONENT = 44
N_PARAMS = 45

# Integrator codes for METHOD.
EULER = 0
RK4 = 1
METHODS = {"euler": EULER, "rk4": RK4}

# Aerodynamic model codes for AERO (see physics/aero.py).
AERO_PAPER = 0
AERO_MEASURED = 1
AEROS = {"paper": AERO_PAPER, "measured": AERO_MEASURED}



class Outcome(IntEnum):
    """How a flight ends: the one list of outcomes, used by the kernels (as plain
    ints), the solvers, the Monte Carlo and the app.

    LINE: crossed the goal line outside the mouth, only when STOP_AT_LINE is set.
    SAVED: would have gone in, but the goalkeeper got a hand to it first; the
    kernels never return it, physics/keeper.py does after the flight.
    """

    GOAL = 0
    WALL = 1
    GROUND = 2
    NET = 3
    TIMEOUT = 4
    LINE = 5
    SAVED = 6

    @property
    def label(self) -> str:
        return self.name.lower()


# Plain ints for the numba kernels (which freeze globals as constants).
GOAL, WALL, GROUND, NET, TIMEOUT, LINE, SAVED = (int(o) for o in Outcome)
OUTCOMES = tuple(o.label for o in Outcome)

# Columns of an `end` row written by the kernels.
END_X, END_Y, END_Z, END_T, END_COST, END_EVALS, END_ROWS, END_VX, END_VY, END_VZ = range(10)
END_COLS = 10

# Entries of the per-scenario aerodynamic constants tuple (kernels.aero_constants).
AC_RE_PER_SPEED = 0  # Re per m/s of relative speed
AC_DRAG = 1  # rho A / (2 m)
AC_MAGNUS_PAPER = 2  # rho A R^2 / m
AC_GRAVITY = 3
AC_WIND_X, AC_WIND_Y, AC_WIND_Z = 4, 5, 6
AC_SPEED_PER_RE = 7  # m/s per unit Re
AC_MODEL = 8  # AERO_PAPER or AERO_MEASURED
AC_RADIUS = 9
AC_MAGNUS_MEASURED = 10  # rho A R / m
AC_RE_CRISIS = 11
AC_INV_RE_WIDTH = 12
AC_CD_SUBCRITICAL = 13
AC_CD_SUPERCRITICAL = 14
AC_CD_SPIN_SCALE = 15
AC_CD_SPIN_EXPONENT = 16
AC_CL_SCALE = 17
AC_CL_EXPONENT = 18

N_GENES = 8
