"""A BloodVessel's R, L, C inverted into a uniform tube (``svzerod_model``; docs/svzerod.md, "The inversion"),
by the law its L was made with: the inertance law.

R and C are formulas (1) and (3) of ``model.physics`` (R = 8 pi mu l / A^2, C = 3 pi l r^3 / (2 E h)) under
every law; L is one of three (``LAWS``):

* ``paper``: formula (2), L = 9 rho l / (4 A) (a hemospice export of the paper model):
  A = 32 pi mu L / (9 rho R), l = 4 L A / (9 rho);
* ``poiseuille``: L = rho l / A, the flat-profile inertance SimVascular's generator of svZeroDSolver vessels
  writes (L = rho l / (pi r^2), R = 8 mu l / (pi r^4)): A = 8 pi mu L / (rho R), l = L A / rho;
* ``womersley``: the physiological model's inertance, L = (rho l / A) Re[1 / (1 - F10(alpha))] at the angular
  frequency omega of the file's heart rate (``physics.womersley_inertance``), alpha = r sqrt(omega rho / mu).
  With A = pi r^2, alpha^2 = A omega rho / (pi mu), so L / R = rho A Re[.] / (8 pi mu) becomes one equation
  in alpha alone:  alpha^2 Re[1 / (1 - F10(alpha))] = 8 omega L / R.  Its left side rises strictly with alpha
  (from 4/3 alpha^2 to alpha^2 - O(alpha); checked on a grid of alpha from 1e-4 to 1e5,
  tests/formats/test_svzerod_inversion.py), so the root is unique; ``scipy.optimize.brentq`` finds it in
  ``ALPHA_BRACKET``, and an L / R outside it is refused. Then A = pi mu alpha^2 / (omega rho) and
  l = R A^2 / (8 pi mu) (formula (1)).

Under each law r = sqrt(A / pi) and h = 3 pi l r^3 / (2 E C).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from generator.errors import InputError, Problem, suggest
from generator.io.files import number
from generator.io.numbers import shown
from generator.model import physics

LAWS = ("paper", "poiseuille", "womersley")
BY_MODEL = {"paper": "paper", "physiological": "womersley"}  # a hemospice export's hemospice.model -> its law
ALPHA_BRACKET = (1e-4, 1e5)  # Womersley numbers the womersley law solves between
ROOT_RTOL = 4 * 2.220446049250313e-16  # brentq's tightest relative tolerance


@dataclass(frozen=True)
class Law:
    """The inertance law of the file's L, why it is this one, and (womersley) the angular frequency."""

    name: str
    why: str
    omega_rad_s: float | None = None

    def describe(self) -> str:
        """The law as the README and the command's printout name it."""
        at = (f" at the heart rate {number(self.omega_rad_s / (2 * math.pi))} Hz" if self.omega_rad_s else "")
        return f"{self.name}{at} ({self.why})"


def law(config: dict, given: str | None, period_s: float) -> Law:
    """The inertance law: ``given`` (``--inertance-law``), else by the file's ``hemospice.model`` (paper ->
    paper, physiological -> womersley), else poiseuille; womersley at 1 / the inflow's period."""
    model = config.get("hemospice", {}).get("model") if isinstance(config.get("hemospice"), dict) else None
    if given is not None:
        if not isinstance(given, str) or given not in LAWS:
            raise InputError([Problem("option --inertance-law", f"unknown inertance law{suggest(shown(given), LAWS)}",
                                      value=shown(given), allowed=", ".join(LAWS))])
        name, why = given, "--inertance-law"
    elif model in BY_MODEL:
        name, why = BY_MODEL[model], f"the file's hemospice.model: {model}"
    else:
        name, why = "poiseuille", ("no hemospice.model in the file: L = rho l / A, as SimVascular's generator "
                                   "of svZeroDSolver vessels writes it" if model is None else
                                   f"the file's hemospice.model {model} has no law of its own: L = rho l / A")
    omega = 2 * math.pi / period_s if name == "womersley" else None
    return Law(name, why, omega)


@dataclass(frozen=True)
class Geometry:
    """A uniform tube (SI) whose formulas (1), (3) and the law's inertance give R, L, C."""

    area: float
    length: float
    radius: float
    thickness: float


def _womersley_area(r: float, l: float, omega: float, density: float, viscosity: float) -> float:
    """The area whose Womersley number solves alpha^2 Re[1 / (1 - F10(alpha))] = 8 omega L / R."""
    from scipy.optimize import brentq

    target = 8.0 * omega * l / r
    g = lambda a: a * a * physics.womersley_impedance_factor(a).real - target  # noqa: E731
    lo, hi = ALPHA_BRACKET
    if not g(lo) < 0 < g(hi):
        raise ValueError(f"8 omega L / R = {number(target)}: no Womersley number alpha from {number(lo)} to {number(hi)} "
                         "gives it")
    alpha = brentq(g, lo, hi, xtol=1e-300, rtol=ROOT_RTOL, maxiter=200)
    return math.pi * viscosity * alpha * alpha / (omega * density)


def _paper(r: float, l: float, _omega, rho: float, mu: float) -> tuple[float, float]:
    area = 32.0 * math.pi * mu * l / (9.0 * rho * r)
    return area, 4.0 * l * area / (9.0 * rho)


def _poiseuille(r: float, l: float, _omega, rho: float, mu: float) -> tuple[float, float]:
    area = 8.0 * math.pi * mu * l / (rho * r)
    return area, l * area / rho


def _womersley(r: float, l: float, omega: float, rho: float, mu: float) -> tuple[float, float]:
    area = _womersley_area(r, l, omega, rho, mu)
    return area, r * area * area / (8.0 * math.pi * mu)


_AREA_LENGTH = dict(zip(LAWS, (_paper, _poiseuille, _womersley)))  # a law -> (A, l) of R and L


def invert(r: float, l: float, c: float, blood, how: Law) -> Geometry:
    """R, L, C (SI) solved for a uniform tube's area, length and wall thickness under the law ``how``;
    ``blood`` has ``density``, ``viscosity`` and ``modulus`` (SI). A ValueError when the womersley law has
    no root in ``ALPHA_BRACKET``."""
    area, length = _AREA_LENGTH[how.name](r, l, how.omega_rad_s, blood.density, blood.viscosity)
    radius = math.sqrt(area / math.pi)
    return Geometry(area, length, radius, 3.0 * math.pi * length * radius ** 3 / (2.0 * blood.modulus * c))


FORMULA = {"paper": "A = 32 pi mu L / (9 rho R), l = 4 L A / (9 rho)",
           "poiseuille": "A = 8 pi mu L / (rho R), l = L A / rho",
           "womersley": "alpha from alpha^2 Re[1 / (1 - F10(alpha))] = 8 omega L / R (scipy's brentq; unique: the left "
                        "side rises with alpha), A = pi mu alpha^2 / (omega rho), l = R A^2 / (8 pi mu)"}
INERTANCE = {"paper": "formula (2), L = 9 rho l / (4 A)", "poiseuille": "L = rho l / A (a flat profile)",
             "womersley": "Womersley's, L = (rho l / A) Re[1 / (1 - F10(alpha))], alpha = r sqrt(omega rho / mu)"}
BY = {"paper": "formulas (1)-(3)", "poiseuille": "formulas (1), (3) and the poiseuille inertance",
      "womersley": "formulas (1), (3) and the womersley inertance"}  # a row's source: what inverted it
