"""Units: the electrical analogy, and the only place conversion factors live.

Base mapping of the paper (section 2), which we keep exactly:
    1 V  = 1 mmHg           (pressure  <-> voltage)
    1 kOhm = 1 Pa s/ml      (resistance <-> resistance)

Everything else follows from these two (derived in ``Convention.consistent``):
    current      1 A = 1 V / 1 Ohm   = 133.322 Pa / (1e-3 Pa s/ml) = 133 322 ml/s
    charge       1 C = 133 322 ml
    capacitance  1 F = 1 C / 1 V     = 133 322 ml / 133.322 Pa    = 1000 ml/Pa  (1 uF = 0.001 ml/Pa)
    inductance   1 H = 1 V s / 1 A   = 133.322 Pa s / 133 322 ml/s = 1e-3 Pa s^2/ml (1 Pa s^2/ml = 1 kH)

The paper prints two other statements that contradict the base mapping
(docs/units.md): "0.01 ml/Pa = 1 uF" (Table 1 itself uses 0.001 ml/Pa = 1 uF) and
"1 Pa s^2/ml = 1 uH" (Table 1's L column). The ``paper`` convention keeps the
Table 1 numbers with their printed labels, i.e. it differs from ``consistent``
only in inductance, by a factor 1e9.

Physical quantities inside hemospice are SI (Pa, m^3, s). Physiological units
(mmHg, ml, ml/s, Pa s/ml ...) and SPICE units (V, A, Ohm, H, F) appear only at
the edges, through the functions below.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from generator.io.numbers import shown
from generator.errors import InputError, Problem, suggest

# --- physical constants and unit factors (exact by definition) -------------
PA_PER_MMHG = 133.322387415  # conventional millimetre of mercury
M3_PER_ML = 1e-6
M2_PER_CM2 = 1e-4
M_PER_CM = 1e-2
PA_PER_MPA = 1e6
KG_PER_G = 1e-3
MICROFARAD_PER_FARAD = 1e6
MS_PER_S = 1e3
CM_PER_M = 100.0
DYN_PER_CM2_PER_PA = 10.0  # 1 Pa = 1 N/m^2 = 1e5 dyn / 1e4 cm^2

# --- SI to cgs (svZeroDSolver's files, as SimVascular writes them: dyn/cm^2, cm^3/s, g/cm^3) ---
CM3_PER_M3 = 1e6
CGS_PER_SI = {
    "pressure": DYN_PER_CM2_PER_PA,                                  # Pa -> dyn/cm^2
    "flow": CM3_PER_M3,                                              # m^3/s -> cm^3/s
    "resistance": DYN_PER_CM2_PER_PA / CM3_PER_M3,                   # Pa s/m^3 -> dyn s/cm^5
    "inertance": DYN_PER_CM2_PER_PA / CM3_PER_M3,                    # Pa s^2/m^3 -> dyn s^2/cm^5
    "compliance": CM3_PER_M3 / DYN_PER_CM2_PER_PA,                   # m^3/Pa -> cm^5/dyn
    "stenosis_coefficient": DYN_PER_CM2_PER_PA / CM3_PER_M3 ** 2,    # Pa s^2/m^6 -> dyn s^2/cm^8
}

# --- the paper's base mapping ----------------------------------------------
VOLT_PER_MMHG = 1.0
OHM_PER_PA_S_PER_ML = 1e3  # 1 kOhm = 1 Pa s/ml


def pa_to_mmhg(pressure_pa: float) -> float:
    return pressure_pa / PA_PER_MMHG


def mmhg_to_pa(pressure_mmhg: float) -> float:
    return pressure_mmhg * PA_PER_MMHG


# Physiological per-ml units <-> SI per-m^3 units.
def volt_to_mmhg(volt):
    """A node voltage as the pressure it stands for (the analogy's 1 V = VOLT_PER_MMHG x 1 mmHg)."""
    return volt / VOLT_PER_MMHG


def farad_to_microfarad(c_f: float) -> float:
    """A capacitance in SPICE's farad, in the uF that Table 1 prints."""
    return c_f * MICROFARAD_PER_FARAD


def resistance_si_to_pa_s_per_ml(r_pa_s_per_m3: float) -> float:
    return r_pa_s_per_m3 * M3_PER_ML


def inertance_si_to_pa_s2_per_ml(l_pa_s2_per_m3: float) -> float:
    return l_pa_s2_per_m3 * M3_PER_ML


def compliance_si_to_ml_per_pa(c_m3_per_pa: float) -> float:
    return c_m3_per_pa / M3_PER_ML


def elastance_mmhg_per_ml_to_si(e_mmhg_per_ml: float) -> float:
    """Ventricular elastance, mmHg/ml -> Pa/m^3."""
    return e_mmhg_per_ml * PA_PER_MMHG / M3_PER_ML


def elastance_si_to_mmhg_per_ml(e_pa_per_m3: float) -> float:
    return e_pa_per_m3 / PA_PER_MMHG * M3_PER_ML


def resistance_pa_s_per_ml_to_si(r_pa_s_per_ml: float) -> float:
    return r_pa_s_per_ml / M3_PER_ML


def inertance_pa_s2_per_ml_to_si(l_pa_s2_per_ml: float) -> float:
    return l_pa_s2_per_ml / M3_PER_ML


def compliance_ml_per_pa_to_si(c_ml_per_pa: float) -> float:
    return c_ml_per_pa * M3_PER_ML


@dataclass(frozen=True)
class Convention:
    """Factors from SI hydraulic quantities to SPICE base units.

    ``ohm_per_si`` multiplies R in Pa s/m^3 to give Ohm, ``henry_per_si`` L in
    Pa s^2/m^3 to give H, ``farad_per_si`` C in m^3/Pa to give F,
    ``volt_per_pa`` a pressure in Pa to give V and ``amp_per_si`` a flow in
    m^3/s to give A.
    """

    name: str
    ohm_per_si: float
    henry_per_si: float
    farad_per_si: float
    volt_per_pa: float
    amp_per_si: float
    description: str
    inertance_label: str  # what 1 Pa s2/ml is in SPICE's inductance unit, as the deck header says

    @staticmethod
    def consistent() -> "Convention":
        volt_per_pa = VOLT_PER_MMHG / PA_PER_MMHG
        ohm_per_si = OHM_PER_PA_S_PER_ML * M3_PER_ML  # Pa s/m^3 -> Pa s/ml -> Ohm
        amp_per_si = volt_per_pa / ohm_per_si  # I = V / R
        farad_per_si = amp_per_si / volt_per_pa  # C = Q / V (charge per volume like current per flow)
        henry_per_si = volt_per_pa / amp_per_si  # L = V s / A
        return Convention(
            "consistent", ohm_per_si, henry_per_si, farad_per_si, volt_per_pa, amp_per_si,
            "derived from 1 V = 1 mmHg and 1 kOhm = 1 Pa s/ml alone (L in kH per Pa s^2/ml)",
            "1 kH = 1 Pa s2/ml",
        )

    @staticmethod
    def paper() -> "Convention":
        base = Convention.consistent()
        # Table 1 prints L in Pa s^2/ml under the label uH: 1 Pa s^2/ml -> 1e-6 H.
        henry_per_si = M3_PER_ML * 1e-6
        return Convention(
            "paper", base.ohm_per_si, henry_per_si, base.farad_per_si, base.volt_per_pa,
            base.amp_per_si,
            "Table 1 numbers with their printed labels: R kOhm, C uF, L uH (1 Pa s^2/ml = 1 uH)",
            "1 uH = 1 Pa s2/ml (the paper's label)",
        )

    # --- conversions used by the netlist and results layers ---------------
    def ohm(self, r_pa_s_per_m3: float) -> float:
        return r_pa_s_per_m3 * self.ohm_per_si

    def henry(self, l_pa_s2_per_m3: float) -> float:
        return l_pa_s2_per_m3 * self.henry_per_si

    def farad(self, c_m3_per_pa: float) -> float:
        return c_m3_per_pa * self.farad_per_si

    def volt(self, pressure_pa: float) -> float:
        return pressure_pa * self.volt_per_pa

    def pressure_mmhg(self, volt: float) -> float:
        return pa_to_mmhg(volt / self.volt_per_pa)

    def flow_ml_s(self, amp: float) -> float:
        return amp / self.amp_per_si / M3_PER_ML

    def volume_ml(self, coulomb: float) -> float:
        return coulomb / self.amp_per_si / M3_PER_ML

    def amp(self, flow_ml_s: float) -> float:
        return flow_ml_s * M3_PER_ML * self.amp_per_si


def power_of_ten(factor: float) -> str:
    """A factor between conventions as a message says it: 1e9, 1e-9 (``1`` for 1)."""
    exponent = round(math.log10(factor))
    return "1" if exponent == 0 else f"1e{exponent}"


CONVENTIONS = ("paper", "consistent")
DEFAULT_CONVENTION = "paper"


def convention(name: str) -> Convention:
    """The named convention, or an InputError that lists the valid names."""
    if isinstance(name, str) and name == "paper":
        return Convention.paper()
    if isinstance(name, str) and name == "consistent":
        return Convention.consistent()
    raise InputError([Problem(
        "option --convention", f"unknown unit convention{suggest(shown(name), CONVENTIONS)}",
        value=shown(name), allowed=", ".join(CONVENTIONS))])


SECONDS_PER_MINUTE = 60.0


def hz_to_bpm(hz: float) -> float:
    """A heart rate in Hz as beats per minute (the interactive page shows bpm; the model takes Hz)."""
    return hz * SECONDS_PER_MINUTE


def bpm_to_hz(bpm: float) -> float:
    return bpm / SECONDS_PER_MINUTE
