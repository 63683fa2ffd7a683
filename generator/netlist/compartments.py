"""Vessels and blocks as series compartments, and the element table.

One compartment k of a vessel split into N (inlet node a, outlet node b):

    a ──R/N──┬──L/N── b          R, L in series along the vessel,
             m       ┴ C/N       C from the outlet to ground (blood stored there)
                     ⏚

R, L and C of the whole vessel come from formulas (1)-(3) (``physics``); every
compartment carries 1/N of each, so the totals do not depend on N.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass

from generator.errors import InputError, Problem
from generator.io.files import number as fmt
from generator.io.ranges import count_range
from generator.model import physics, units
from generator.model.data import DataSet, Vessel
from generator.model.model import Model
from generator.model.options import MAX_TOTAL_COMPARTMENTS


def vessel_rlc(ds: DataSet, vessel: Vessel) -> physics.RLC:
    """R, L, C of a whole vessel: formulas (1)-(3), summed over its segments when its area
    changes along it (the radius follows the area; wall thickness and modulus are kept).
    A model with Womersley's inertance or a tapered vessel: the sum of ``vessel_parts``."""
    if ds.inertance != "formula2" or vessel.properties.taper_area_ratio != 1.0:
        return vessel_parts(ds, vessel, 1)[0]
    p = vessel.properties
    r = l = c = 0.0
    for fraction, area_factor in vessel.segments:
        area = p.area_m2 * area_factor
        part = physics.vessel_rlc(p.length_m * fraction, area, p.radius_m * area_factor ** 0.5, p.thickness_m,
                                  p.modulus_pa, ds.viscosity_pa_s, ds.density_kg_m3)
        r, l, c = r + part.r_pa_s_per_m3, l + part.l_pa_s2_per_m3, c + part.c_m3_per_pa
    return physics.RLC(r * vessel.r_factor, l, c)


def womersley_omega_rad_s(ds: DataSet) -> float | None:
    """The angular frequency Womersley's inertance is taken at (the model's heart rate), or None
    for formula (2)."""
    return 2 * math.pi * ds.parameters["heart_rate"].value if ds.inertance == "womersley" else None


def side_branch_fractions(ds: DataSet, vessel: str) -> list[float]:
    """Where along ``vessel`` (fractions of its length, strictly inside) beds branch off it."""
    return sorted({b.attach_fraction for b in ds.beds_at(vessel) if 0 < b.attach_fraction < 1})


def compartment_bounds(ds: DataSet, vessel: Vessel, n: int) -> list[float]:
    """The n + 1 boundaries (fractions of the length) of a vessel's compartments: equal lengths,
    except that a bed branching off along the vessel sits exactly on a boundary. The vessel is cut
    at those fractions and its n compartments shared among the pieces by length (largest remainder,
    at least one each while n allows); so the branch's place does not move with the count."""
    cuts = side_branch_fractions(ds, vessel.name)
    if not cuts:
        return [k / n for k in range(n + 1)]
    edges = [0.0] + cuts + [1.0]
    lengths = [b - a for a, b in zip(edges, edges[1:])]
    if n < len(lengths):  # too few compartments for every piece: the equal split (beds at the nearest boundary)
        return [k / n for k in range(n + 1)]
    share = [max(1, int(n * x)) for x in lengths]
    while sum(share) > n:
        i = max(range(len(share)), key=lambda j: (share[j] - n * lengths[j], share[j]))
        share[i] -= 1
    while sum(share) < n:
        i = max(range(len(share)), key=lambda j: n * lengths[j] - share[j])
        share[i] += 1
    out = [0.0]
    for (a, b), m in zip(zip(edges, edges[1:]), share):
        out += [a + (b - a) * (k + 1) / m for k in range(m - 1)] + [b]  # the cut itself, exactly
    return out


def wall_relaxation_times(ds: DataSet, vessel: Vessel, n: int) -> list[float]:
    """The Kelvin-Voigt relaxation time (s) of each of ``n`` compartments of a vessel: 0 without a wall
    law (elastic: the paper model); else ``physics.kelvin_voigt_relaxation_time`` with the diameter at
    the compartment's middle (taper and stenosis segments included)."""
    wall = ds.walls.get(vessel.name) if ds.walls else None
    if wall is None:
        return [0.0] * n
    p = vessel.properties
    out = []
    bounds = compartment_bounds(ds, vessel, n)
    for k in range(n):
        x = (bounds[k] + bounds[k + 1]) / 2
        factor = next((f for s0, s1, f in segment_pieces(vessel) if s0 <= x <= s1), 1.0)
        radius = (p.radius_m + (p.radius_m * p.taper_area_ratio ** 0.5 - p.radius_m) * x) * factor ** 0.5
        out.append(physics.kelvin_voigt_relaxation_time(wall.gamma_b0_kg_s, wall.gamma_b1_kg_m_s, 2 * radius,
                                                        p.modulus_pa, p.thickness_m))
    return out


def segment_pieces(vessel: Vessel) -> list[tuple[float, float, float]]:
    """(start, end, area factor) of the vessel's segments, as fractions of its length."""
    out, x = [], 0.0
    for fraction, factor in vessel.segments:
        out.append((x, x + fraction, factor))
        x += fraction
    return out


def vessel_parts(ds: DataSet, vessel: Vessel, n: int) -> list[physics.RLC]:
    """R, L, C of each of ``n`` compartments of a vessel (``compartment_bounds``: equal lengths but
    where a side branch leaves), each integrated over its own piece of the length: the radius tapers linearly from the inlet's to the outlet's
    (``taper_area_ratio`` = outlet area / inlet area), a stenosis or aneurysm segment scales the
    area where it lies; formulas (1) and (3) per unit length, and formula (2) or Womersley's
    inertance at the heart rate (``DataSet.inertance``)."""
    p = vessel.properties
    omega = womersley_omega_rad_s(ds)
    bounds = segment_pieces(vessel)
    edges = compartment_bounds(ds, vessel, n)
    parts = []
    for k in range(n):
        a, b = edges[k], edges[k + 1]
        total = [0.0] * 5
        for s0, s1, factor in bounds:
            lo, hi = max(a, s0), min(b, s1)
            if hi > lo:
                x = physics.tube_rlc(p.length_m, p.area_m2, p.radius_m, p.thickness_m, p.modulus_pa,
                                     ds.viscosity_pa_s, ds.density_kg_m3, omega, p.taper_area_ratio, lo, hi, factor)
                total = [u + v for u, v in zip(total, (x.r_pa_s_per_m3, x.l_pa_s2_per_m3, x.c_m3_per_pa,
                                                        x.l_inf_pa_s2_per_m3, x.r_w_pa_s_per_m3))]
        r, l, c, l_inf, r_w = total
        parts.append(physics.RLC(r * vessel.r_factor, l, c, l_inf, r_w * vessel.r_factor))
    return parts


def parts(model: Model, vessel: Vessel, n: int) -> list[physics.RLC]:
    """The ``n`` compartments of a vessel as the model's variant builds them: each integrated over its
    own piece (``vessel_parts``; ``Variant.integrate_compartments``), or the whole vessel's R, L, C
    (formulas (1)-(3), ``vessel_rlc``) split into equal parts."""
    if model.variant.integrate_compartments:
        return vessel_parts(model.data, vessel, n)
    return [vessel_rlc(model.data, vessel).split(n)] * n


def wave_speed_m_s(ds: DataSet, vessel: Vessel) -> float:
    """The circuit's own wave speed along a vessel, length / sqrt(L C) of its whole R-L-C (formulas
    (2) and (3): sqrt(16/27) of the Moens-Korteweg speed; Womersley's inertance, between 1 and 4/3
    rho / A: 1.0-1.15 times Moens-Korteweg's)."""
    return physics.wave_speed_m_s(vessel.properties.length_m, vessel_rlc(ds, vessel))


def criterion_count(ds: DataSet, vessel: Vessel) -> int:
    """Compartments of a vessel in the physiological model: at least ``compartments_per_wavelength``
    per shortest wavelength c / (max_harmonic x heart rate) (data/physiological/model.csv), c the
    circuit's wave speed over the whole vessel (along a tapered one, length / sqrt(L C) of the sums lies
    below every piece's own speed: the count is the finer)."""
    p = ds.parameters
    shortest_m = wave_speed_m_s(ds, vessel) / (p["max_harmonic"].value * p["heart_rate"].value)
    return max(1, math.ceil(p["compartments_per_wavelength"].value * vessel.properties.length_m / shortest_m))


def count(model: Model, vessel: str) -> int:
    """Compartments of ``vessel``: ``--compartments-for`` when given; else ``--compartments`` (paper
    model), or the physics criterion times ``--compartments`` (physiological model)."""
    o = model.options
    override = dict(o.compartments_for)
    if vessel in override:
        return override[vessel]
    if not model.variant.compartments_by_wavelength:
        return o.compartments
    return o.compartments * criterion_count(model.data, model.data.vessel(vessel))


def check_total(model: Model) -> int:
    """The compartments of the whole tree; more than MAX_TOTAL_COMPARTMENTS is an InputError, raised
    before anything is built (counting is linear in the vessel count)."""
    total = sum(count(model, v.name) for v in model.data.vessels)
    if total > MAX_TOTAL_COMPARTMENTS:
        raise InputError([Problem(
            "option --compartments", f"too many compartments in the tree ({len(model.data.vessels)} vessels)",
            value=str(total), allowed=f"{count_range(1, MAX_TOTAL_COMPARTMENTS).text()} in all "
                                      "(MAX_TOTAL_COMPARTMENTS in generator/model/options.py)")])
    return total


VESSEL_ROW = "vessel"  # the kind column of a vessel's rows (a block's is its group)


@dataclass(frozen=True)
class ElementRow:
    """One compartment of a vessel or block, physiological and SPICE values."""

    name: str  # vessel or block
    category: str  # "vessel" or the block's group (the element table's kind column)
    table1_row: int | None
    mirrored: bool
    compartment: int
    compartments: int
    rlc: physics.RLC  # SI, this compartment
    r_ohm: float
    l_h: float
    c_f: float

    @property
    def is_vessel(self) -> bool:
        return self.category == VESSEL_ROW


def element_rows(model: Model) -> list[ElementRow]:
    """Every vessel compartment (anatomical order), then every block; a physiological model's vessel
    compartments each integrated over its own piece (``vessel_parts``)."""
    ds, options = model.data, model.options
    conv = units.convention(options.convention)
    check_total(model)
    rows: list[ElementRow] = []

    def add(name, kind, row1, mirrored, parts: list[physics.RLC]) -> None:
        for k, part in enumerate(parts, start=1):
            rows.append(ElementRow(name, kind, row1, mirrored, k, len(parts), part,
                                   conv.ohm(part.r_pa_s_per_m3), conv.henry(part.l_pa_s2_per_m3),
                                   conv.farad(part.c_m3_per_pa)))

    for v in ds.vessels:
        n = count(model, v.name)
        parts_ = parts(model, v, n)
        add(v.name, VESSEL_ROW, v.properties.table1_row, v.mirrored, parts_)
    for b in ds.blocks.values():
        add(b.name, b.group, None, False, [physics.RLC(b.r_pa_s_per_m3, b.l_pa_s2_per_m3, b.c_m3_per_pa)])
    return rows


ELEMENT_COLUMNS = ("vessel", "kind", "table1_row", "mirrored", "compartment", "compartments",
                   "R_ohm", "L_H", "C_F", "R_pa_s_per_ml", "L_pa_s2_per_ml", "C_ml_per_pa")
# the physiological model's own: its inertance and viscous-loss choices, the ladder and the wall
PHYSIOLOGICAL_COLUMNS = ("inertance", "viscous_loss", "L_inf_pa_s2_per_ml", "R_x_pa_s_per_ml", "L_x_pa_s2_per_ml",
                         "wall_tau_s")


def element_table_csv(model: Model) -> str:
    """``results/elements.csv``: one line per compartment, SPICE and physiological units; the
    physiological model adds PHYSIOLOGICAL_COLUMNS (blank for blocks)."""
    physio = model.variant.wave_vessels
    ds = model.data
    omega = womersley_omega_rad_s(ds)
    taus = {v.name: wall_relaxation_times(ds, v, count(model, v.name)) for v in ds.vessels} if physio else {}
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(ELEMENT_COLUMNS + (PHYSIOLOGICAL_COLUMNS if physio else ()))
    for r in element_rows(model):
        line = [r.name, r.category, "" if r.table1_row is None else r.table1_row,
                "yes" if r.mirrored else "no", r.compartment, r.compartments,
                fmt(r.r_ohm), fmt(r.l_h), fmt(r.c_f),
                fmt(units.resistance_si_to_pa_s_per_ml(r.rlc.r_pa_s_per_m3)),
                fmt(units.inertance_si_to_pa_s2_per_ml(r.rlc.l_pa_s2_per_m3)),
                fmt(units.compliance_si_to_ml_per_pa(r.rlc.c_m3_per_pa))]
        if physio:
            if not r.is_vessel:
                line += ["", "", "", "", "", ""]
            else:
                ladder = (physics.viscous_ladder(r.rlc, omega) if ds.viscous_loss == "womersley" else None)
                line += [ds.inertance, ds.viscous_loss,
                         fmt(units.inertance_si_to_pa_s2_per_ml(r.rlc.l_inf_pa_s2_per_m3)) if ladder else "",
                         fmt(units.resistance_si_to_pa_s_per_ml(ladder[0])) if ladder else "",
                         fmt(units.inertance_si_to_pa_s2_per_ml(ladder[1])) if ladder else "",
                         fmt(taus[r.name][r.compartment - 1])]
        w.writerow(line)
    return out.getvalue()
