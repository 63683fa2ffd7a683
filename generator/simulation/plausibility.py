"""Is a solution a circulation? The one place that judges a simulated beat (``simulate`` runs it on
every solution; ``summary.json``'s ``plausibility``; the CLI warns and exits ``Exit.IMPLAUSIBLE``).

A circuit can be periodic and still no circulation: with the arterioles' compliance at 100 ml/Pa
(inside the block table's range) the paper model settles to a left atrium of -98 mmHg, its veins
holding -5 900 ml. Each check below has a bound with its reason; every bound is a named constant.

    min_pressure_mmhg      the lowest pressure of any chamber or vessel node over the beat
                           >= MIN_PRESSURE_MMHG (-5 mmHg). The lowest pressures of an intact
                           circulation are the ventricles' early-diastolic suction, a few mmHg below
                           zero when filling is prevented (Nikolic et al., Circ Res 1988; Katz 1930);
                           the great veins collapse rather than hold a lower transmural pressure.
                           The PWL ventricles' driving-source nodes and the elastance ventricles'
                           volume nodes (a voltage that is a volume) are no blood pressures: left out.
    lowest_pressure_mmhg   the same lowest pressure <= MAX_LOWEST_PRESSURE_MMHG (30 mmHg): somewhere
                           in an intact circulation (the ventricles in early diastole, the atria)
                           the pressure falls to a few mmHg each beat (a normal right atrium holds
                           2-6 mmHg); even where the diastolic pressures equalise, in tamponade or
                           decompensated heart failure, they stay near 15-25 mmHg. A loop overfilled
                           to above 30 mmHg everywhere (the paper model with a stressed volume of
                           9 000 ml, inside the parameter's range: 42.7 mmHg at its lowest) is no
                           circulation a body keeps.
    max_pressure_mmhg      the highest pressure of any chamber or vessel node over the beat
                           <= MAX_PRESSURE_MMHG (300 mmHg): resting systolic pressures stay below
                           about 250-300 mmHg even in a hypertensive crisis; the higher peaks recorded
                           (about 480 mmHg in maximal lifts, MacDougall et al., J Appl Physiol 1985)
                           come with a Valsalva strain, which no model here simulates. The
                           physiological model with a stressed volume of 4 000 ml (inside the
                           parameter's range) reached 369 mmHg in its aorta.
    <group>_volume_ml      the smallest stressed volume that a capacitor group (systemic_arterial,
                           systemic_venous, pulmonary, heart: the capacitors to ground of the
                           group) holds over the beat >= 0 ml. The groups share the stressed volume
                           of the closed loop between them; a group below zero holds less blood than
                           none, which the other groups then hold too much of (a stressed volume of
                           1 ml still gave the paper model 109 / 52 mmHg: its veins held -127 ml).
                           The PWL ventricles' series capacitors are left out: their charge
                           C (P_v - P_source) is no chamber volume and is negative in the paper model.
    <chamber>_ventricle_volume_ml   the smallest volume of an elastance ventricle (a real chamber
                           volume, V0 included) >= 0 ml; only for a variant with elastance ventricles.
    heart_mass_balance     (max - min) / max of the four valves' net volumes over the beat
                           <= MASS_BALANCE_REL: what enters each side of the heart leaves it, and
                           the right heart pumps what the left does.
    bed_mass_balance       |aortic valve mean flow - sum of the beds' mean inflows| / aortic mean flow
                           <= MASS_BALANCE_REL: what the heart ejects reaches the beds (the beds:
                           per-bed meters where the model has them, else the terminal vessels' inflows).
    stressed_volume        |volume the loop holds at the end of the last beat (every capacitor's
                           charge in the run's final state) - the model's stressed volume| / the
                           model's stressed volume <= STRESSED_VOLUME_REL: the loop is started with
                           the model's volume (initial_state.match_volume) and a closed loop keeps it;
                           a path to ground that is not a capacitor (a leak) or an integration that
                           loses charge shows here.
    steady_state           the steady criterion's largest measure as a fraction of its tolerance
                           (``steady``: beat-to-beat pressure, stroke volume, valve balance) <= 1.

MASS_BALANCE_REL is the steady criterion's own stroke tolerance (0.5 %): a beat whose volumes still
move by more between the valves is not periodic; the default models' beats balance within 0.2 %
(tests/simulation/test_solution_api.py integrates it independently). Mean flow in equals mean flow
out only in a periodic beat: in a beat that is not steady the two mass balances are reported but not
judged (``plausible`` leaves them out; the steady state has its own flag and exit code).

``plausible`` (summary.json ``plausibility.plausible``): every check passed but the steady state's
(and the mass balances in a beat that is not steady).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from generator.model import units
from generator.netlist.circuit import GROUND, Circuit
from generator.netlist.layout import Layout
from generator.results.waveforms import Waveforms
from generator.simulation import steady

MIN_PRESSURE_MMHG = -5.0  # ventricular diastolic suction; no vessel or chamber goes lower (module docstring)
MAX_LOWEST_PRESSURE_MMHG = 30.0  # the lowest pressure of the loop stays below: filling pressures (docstring)
MAX_PRESSURE_MMHG = 300.0  # the highest pressure of the loop stays below: resting systolic pressures (docstring)
MIN_VOLUME_ML = 0.0  # no compartment group or chamber holds less than no blood
MASS_BALANCE_REL = steady.STROKE_TOL  # the steady criterion's stroke tolerance (module docstring)
STRESSED_VOLUME_REL = steady.STROKE_TOL  # the loop's volume against the model's, as relative as the valves'
CAPACITOR_GROUPS = ("systemic_arterial", "systemic_venous", "pulmonary", "heart")


@dataclass(frozen=True)
class Check:
    """One plausibility check: its measured ``value``, the ``bound`` (``rule`` "at least" or "at
    most") in ``unit``, ``where`` the worst value was found, and whether it ``passed``."""

    name: str
    value: float | None  # None: not a finite number (and so failed)
    rule: str
    bound: float
    unit: str
    where: str = ""

    @property
    def passed(self) -> bool:
        if self.value is None:
            return False
        return self.value >= self.bound if self.rule == "at least" else self.value <= self.bound

    def entry(self) -> dict:
        return {"value": self.value, "rule": self.rule, "bound": self.bound, "unit": self.unit, "where": self.where,
                "passed": self.passed}

    def text(self) -> str:
        shown = "not a number" if self.value is None else f"{self.value:.4g}"
        unit = f" {self.unit}" if self.unit else ""
        place = f" at {self.where}" if self.where else ""
        return f"{self.name} {shown}{unit}{place} (allowed: {self.rule} {self.bound:g}{unit})"


def _finite(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _mean(w: Waveforms, key: str) -> float:
    t = w.time_s
    return float(np.trapezoid(w[key], t) / (t[-1] - t[0]))


def not_pressures(circuit: Circuit, layout: Layout) -> set[str]:
    """The nodes whose voltage is no blood pressure: a PWL ventricle's source node, an elastance
    ventricle's volume node (every node of a ventricle's source or capacitor but the chamber's own)."""
    elements = {e.name: e for e in circuit.elements()}
    chambers = {f"{c}_ventricle" for c in layout.ventricle_cap}
    names = list(layout.ventricle_cap.values()) + list(layout.ventricle_source.values())
    return {n for name in names for n in elements[name].nodes if n != GROUND and n not in chambers}


def pressure_checks(beat: Waveforms, circuit: Circuit, layout: Layout) -> list[Check]:
    """The lowest pressure of the loop (not below the suction bound, not above the filling bound) and
    the highest (not above the resting-systolic bound), over the chamber and vessel nodes."""
    skip = not_pressures(circuit, layout)
    series = [(k[len("pressure:"):], v) for k, v in beat.series.items()
              if k.startswith("pressure:") and k[len("pressure:"):] not in skip]
    low, low_node = min((float(np.min(v)), node) for node, v in series)
    high, high_node = max((float(np.max(v)), node) for node, v in series)
    return [Check("min_pressure_mmhg", _finite(low), "at least", MIN_PRESSURE_MMHG, "mmHg", low_node),
            Check("lowest_pressure_mmhg", _finite(low), "at most", MAX_LOWEST_PRESSURE_MMHG, "mmHg", low_node),
            Check("max_pressure_mmhg", _finite(high), "at most", MAX_PRESSURE_MMHG, "mmHg", high_node)]


def volume_checks(beat: Waveforms, circuit: Circuit, layout: Layout) -> list[Check]:
    """The smallest volume each capacitor group holds over the beat (capacitors to ground), and each
    elastance ventricle's smallest volume."""
    conv = units.convention(layout.convention)
    series_caps = set(layout.ventricle_cap.values()) if not layout.variant.elastance_ventricles else set()
    volume = {g: np.zeros_like(beat.time_s) for g in CAPACITOR_GROUPS}  # (a group without capacitors: 0)
    for e in circuit.elements():
        if e.kind != "C" or e.name in series_caps or GROUND not in e.nodes:
            continue
        node = next(n for n in e.nodes if n != GROUND)
        group = layout.capacitor_group.get(e.name, "ungrouped")
        volume[group] = volume.get(group, 0.0) + conv.volume_ml(e.value * beat.pressure(node) * units.VOLT_PER_MMHG)
    out = []
    for g in volume:
        i = int(np.argmin(volume[g]))
        out.append(Check(f"{g}_volume_ml", _finite(volume[g][i]), "at least", MIN_VOLUME_ML, "ml",
                         f"t = {beat.time_s[i] - beat.time_s[0]:.4f} s"))
    if layout.variant.elastance_ventricles:
        for chamber in layout.ventricle_cap:
            v = beat[f"volume:{chamber}_ventricle"]
            out.append(Check(f"{chamber}_ventricle_volume_ml", _finite(np.min(v)), "at least", MIN_VOLUME_ML, "ml"))
    return out


def balance_checks(beat: Waveforms, layout: Layout, summary: dict) -> list[Check]:
    """What enters the heart leaves it; what the heart ejects reaches the beds."""
    out = [Check("heart_mass_balance", _finite(summary["valve_flow_imbalance"]), "at most", MASS_BALANCE_REL, "")]
    ejected = _mean(beat, f"flow:{layout.valve_meter['aortic']}")
    meters = list(layout.bed_meter.values()) or [layout.vessel_flow[v] for v in layout.terminal_vessels]
    beds = sum(_mean(beat, f"flow:{m}") for m in meters)
    out.append(Check("bed_mass_balance", _finite(abs(ejected - beds) / abs(ejected)) if ejected else None,
                     "at most", MASS_BALANCE_REL, "", f"aortic valve {ejected:.4g} ml/s, beds {beds:.4g} ml/s"))
    return out


def _ratio(measure: float, tolerance: float) -> float:
    """``measure`` as a fraction of ``tolerance`` (a zero tolerance: met only by a zero measure)."""
    if tolerance > 0:
        return measure / tolerance
    return 0.0 if measure == 0 else math.inf


def judge(beat: Waveforms, circuit: Circuit, layout: Layout, summary: dict, stressed_volume_ml: float,
          periodicity: steady.Periodicity, held_ml: float) -> list[Check]:
    """Every check of the module docstring on the last beat of a solution; ``summary``: its
    metrics so far (the valves' balance); ``held_ml``: the volume the loop holds at the end of the
    last beat (``initial_state.stored_volume_ml`` of the final state)."""
    held = held_ml
    per = periodicity
    ratios = {"beat-to-beat pressure": _ratio(per.max_beat_change_mmhg, steady.PRESSURE_TOL_MMHG),
              "stroke volume": _ratio(per.max_stroke_change, steady.STROKE_TOL),
              "valve flow balance": _ratio(per.flow_imbalance, steady.STROKE_TOL)}
    worst = max(ratios, key=lambda k: ratios[k])
    return [*pressure_checks(beat, circuit, layout), *volume_checks(beat, circuit, layout),
            *balance_checks(beat, layout, summary),
            Check("stressed_volume", _finite(abs(held - stressed_volume_ml) / stressed_volume_ml), "at most",
                  STRESSED_VOLUME_REL, "", f"the loop holds {held:.6g} ml, the model's {stressed_volume_ml:.6g} ml"),
            Check("steady_state", _finite(ratios[worst]), "at most", 1.0, "of its tolerance", worst)]


STEADY_ONLY = ("heart_mass_balance", "bed_mass_balance")  # judged only in a steady beat (module docstring)


def entry(checks: list[Check]) -> dict:
    """``summary.json``'s ``plausibility``: whether the result is a circulation (``plausible``), and
    each check."""
    out = {"checks": {c.name: c.entry() for c in checks}}
    return {"plausible": not failures({"plausibility": out}), **out}


def failures(summary: dict, steady_too: bool = False) -> list[str]:
    """The failed checks of a summary's ``plausibility`` as text: the steady state left out unless
    ``steady_too`` (it has its own warning and exit code), and with it the mass balances of a beat
    that is not steady."""
    checks = summary.get("plausibility", {}).get("checks", {})
    steady_beat = checks.get("steady_state", {}).get("passed", True)
    out = []
    for name, c in checks.items():
        if c["passed"] or (not steady_too and (name == "steady_state" or (name in STEADY_ONLY and not steady_beat))):
            continue
        out.append(Check(name, c["value"], c["rule"], c["bound"], c["unit"], c["where"]).text())
    return out


def plausible(summary: dict) -> bool:
    """Whether every check but the steady state passed (that has its own code, ``Exit.NOT_STEADY``)."""
    return not failures(summary)
