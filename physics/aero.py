"""The aerodynamic models, in plain Python: their sources, their constants, and
their coefficients as functions (for plots, tests and the docs). The numba
kernels in `physics.core.kernels` compute the same formulas inside the step loop.

Two models:

- ``paper``: section 2 of Zohdi (2023). Chow's piecewise C_D(Re) (after eq. 2.5)
  and C_L = |omega| R / |v - v^f| (eq. 2.4) in the force of eq. (2.3),
  rho C_L A R omega x (v - v^f).
- ``measured``: a fit to wind-tunnel and trajectory data for a modern 14-panel ball
  (adidas Teamgeist).
  - Drag: Goff & Carre, "Soccer ball lift coefficients via trajectory analysis",
    Eur. J. Phys. 31 (2010) 775-784, their eq. (3) for a ball without spin,
    C_D = 0.155 + 0.346 / (1 + exp((v - 12.19 m/s) / 1.309 m/s)), fitted to
    Asai et al.'s Teamgeist wind-tunnel data (Sports Eng. 10, 2007, 101-110), and
    their eq. (4) for a spinning ball above the crisis, C_D = 0.4127 S**0.3056.
    We join the two with the crisis' own logistic weight f (the supercritical
    share): C_D = (1 - f) 0.501 + f max(0.155, 0.4127 S**0.3056). At S = 0 that is
    eq. (3) exactly; above the crisis with S >= 0.05 it is eq. (4) exactly; it is
    continuous everywhere, where the two published branches alone jump.
  - The crisis is placed in Reynolds number, not speed, so that thin air moves it
    to higher speeds: Re_c = rho v_c D / mu at the conditions of the fit, rho = 1.2
    kg/m^3 and A = 0.0375 m^2 (both stated by Goff & Carre 2010), and mu of air
    at 20 degC (1.813e-5 Pa s; our assumption, the paper gives no viscosity).
  - Lift: C_L = 0.385 S**0.25 in the usual definition F = (1/2) rho C_L A |u|^2,
    the fit of D. Palmer, "Physics for Game Programmers" (Apress, 2005), eq. 7.56,
    to the University of Sheffield's fired-ball data at 18 m/s (Carre, Asai,
    Akatsuka & Haake, "The curve kick of a football II: flight through the air",
    Sports Eng. 5, 2002, 193-200). It rises steeply to about 0.25 at S = 0.15 and
    then levels off (0.29 at S = 0.3, 0.32 at 0.5), as the data of Goff & Carre
    (2010) do, where the paper's C_L = S keeps growing.

Note on the paper's lift: eq. (2.3) multiplies its C_L by rho A R |omega| |u|, not
by (1/2) rho A |u|^2, so in the usual definition its lift coefficient is
2 S C_L = 2 S**2 (0.18 at S = 0.3, 0.5 at S = 0.5, 2 at S = 1). That is why the
paper's ball curls less early in the flight and much more late, as it slows.
"""

from __future__ import annotations

import math

import numpy as np

from physics import atmosphere
from physics.ball import BallType, default_ball
from physics.core import kernels
from physics.core import layout as L

MODELS = tuple(L.AEROS)


# Goff & Carre (2010), as published: eq. (3), C_D = a + b / (1 + exp((v - v_c) /
# v_s)) with a = GC_SUPER, b = GC_DROP; eq. (4), C_D = GC_SPIN_SCALE S**GC_SPIN_EXPONENT.
# The ball types of assets/balls/ carry the coefficients the kernels fly with
# (physics/ball.py); assets/balls/teamgeist.json is these fits.
GC_SUPER = 0.155
GC_DROP = 0.346
GC_SPIN_SCALE = 0.4127
GC_SPIN_EXPONENT = 0.3056
GC_CRISIS_SPEED_MPS = 12.19
GC_CRISIS_WIDTH_MPS = 1.309
# The Sheffield lift fit (Palmer 2005 on Carre et al. 2002): C_L = 0.385 S**0.25.
SHEFFIELD_LIFT_SCALE = 0.385
SHEFFIELD_LIFT_EXPONENT = 0.25

# The conditions of the drag fit, for placing the crisis in Reynolds number.
FIT_DENSITY_KG_M3 = 1.2
FIT_AREA_M2 = 0.0375
FIT_DIAMETER_M = 2.0 * math.sqrt(FIT_AREA_M2 / math.pi)
FIT_VISCOSITY_PA_S = atmosphere.viscosity_pa_s(293.15)
RE_PER_MPS_AT_FIT = FIT_DENSITY_KG_M3 * FIT_DIAMETER_M / FIT_VISCOSITY_PA_S
RE_CRISIS = RE_PER_MPS_AT_FIT * GC_CRISIS_SPEED_MPS
RE_CRISIS_WIDTH = RE_PER_MPS_AT_FIT * GC_CRISIS_WIDTH_MPS


def chow_drag_coefficient(reynolds: float) -> float:
    """Chow's piecewise C_D(Re), as the paper gives it (section 2): the kernel's own."""
    return float(kernels.chow_drag_coefficient(float(reynolds)))


def supercritical_share(reynolds: float, ball: BallType | None = None) -> float:
    """f of the measured model: 0 well below the drag crisis, 1 well above it."""
    return (ball or default_ball()).supercritical_share(reynolds)


def measured_drag_coefficient(reynolds: float, spin_parameter: float,
                              ball: BallType | None = None) -> float:
    return (ball or default_ball()).drag_coefficient(reynolds, spin_parameter)


def measured_lift_coefficient(spin_parameter: float, ball: BallType | None = None) -> float:
    """C_L in the usual definition, F = (1/2) rho C_L A |u|^2 (S of the transverse spin)."""
    return (ball or default_ball()).lift_coefficient(spin_parameter)


def sheffield_lift_coefficient(spin_parameter: float) -> float:
    """The Sheffield fit as published (Palmer 2005, eq. 7.56): 0.385 S**0.25."""
    s = float(spin_parameter)
    return SHEFFIELD_LIFT_SCALE * s**SHEFFIELD_LIFT_EXPONENT if s > 0 else 0.0


def paper_lift_coefficient(spin_parameter: float) -> float:
    """The paper's lift (2.3)-(2.4) in the usual definition: 2 S**2."""
    return 2.0 * spin_parameter * spin_parameter


def drag_coefficient(model: str, reynolds: float, spin_parameter: float,
                     ball: BallType | None = None) -> float:
    if model == "paper":
        return chow_drag_coefficient(reynolds)
    return measured_drag_coefficient(reynolds, spin_parameter, ball)


def lift_coefficient(model: str, spin_parameter: float, ball: BallType | None = None) -> float:
    """C_L in the usual definition, F = (1/2) rho C_L A |u|^2, for either model."""
    if model == "paper":
        return paper_lift_coefficient(spin_parameter)
    return measured_lift_coefficient(spin_parameter, ball)


def goff_carre_no_spin(speed_mps: float) -> float:
    """Goff & Carre (2010) eq. (3) as published, in speed (for tests and plots)."""
    return GC_SUPER + GC_DROP / (1.0 + math.exp((speed_mps - GC_CRISIS_SPEED_MPS)
                                                / GC_CRISIS_WIDTH_MPS))


def goff_carre_spinning(spin_parameter: float) -> float:
    """Goff & Carre (2010) eq. (4) as published (S > 0.05, above the crisis)."""
    return GC_SPIN_SCALE * spin_parameter**GC_SPIN_EXPONENT


def crisis_speed_mps(density_kg_m3: float, viscosity_pa_s: float, radius_m: float,
                     ball: BallType | None = None) -> float:
    """Speed at the middle of the measured model's drag crisis in the given air."""
    return (ball or default_ball()).crisis_speed_mps(density_kg_m3, viscosity_pa_s, radius_m)


def vectorised(fn):
    """Elementwise over numpy arrays, for plots."""
    return np.vectorize(fn, otypes=[np.float64])
