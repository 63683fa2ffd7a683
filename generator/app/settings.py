"""What the interactive page's controls say, and the model they make (no Panel here).

``Settings`` holds the controls in the units a user reads (beats per minute, percent, factors);
``model_of(base, settings)`` applies only what differs from the base (the base's own settings give
the base model itself, so its result is ``simulate(base)``'s). Every value goes through the model's
own ``with_*`` checks: a bad one is an ``InputError``, which the page shows as a message.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from generator.errors import InputError, Problem
from generator.model.model import Model
from generator.model.data import VALVES
from generator.model.units import bpm_to_hz, hz_to_bpm

MODELS = ("physiological", "paper")
NONE = "none"
VALVE_LESIONS = ("stenosis", "regurgitation")
# the aorta's own segments: what "aortic stiffness" stiffens (scenarios/aortic_stiffening.toml)
AORTA = ("asc_aorta", "thoracic_aorta", "abdominal_aorta_1", "abdominal_aorta_2")
# a valve lesion's default severity, Pa s/ml (scenarios/aortic_valve_stenosis.toml, mitral_regurgitation.toml)
LESION_DEFAULT_PA_S_PER_ML = {"stenosis": 20.0, "regurgitation": 150.0}
CONTRACTILITY_NOTE = ("contractility (Ees) needs elastance ventricles: the paper model's ventricles are pressure "
                      "sources with a fixed waveform, so it has no contractility to change")


@dataclass(frozen=True)
class Settings:
    """The page's controls. Factors multiply the base model's values (1: unchanged)."""

    heart_rate_bpm: float
    stiffness_factor: float = 1.0  # Young's modulus of the aorta (AORTA) x this
    stenosis_vessel: str = NONE
    stenosis_percent: float = 0.0  # area reduction of the whole vessel, %
    valve: str = NONE
    valve_lesion: str = "stenosis"
    valve_resistance_pa_s_per_ml: float = LESION_DEFAULT_PA_S_PER_ML["stenosis"]
    peripheral_resistance_factor: float = 1.0
    contractility_factor: float = 1.0  # left ventricle's Ees x this (elastance ventricles only)

    def replace(self, **changes) -> "Settings":
        return dataclasses.replace(self, **changes)


def base_model(name: str) -> Model:
    """The named model a page starts from (``MODELS``)."""
    if name not in MODELS:
        raise InputError([Problem("interactive page", "unknown model", value=str(name), allowed=", ".join(MODELS))])
    return Model.named(name)


def defaults(base: Model) -> Settings:
    """The settings that give ``base`` itself."""
    return Settings(heart_rate_bpm=round(hz_to_bpm(base.heart_rate_hz), 1))


def has_contractility(base: Model) -> bool:
    return base.variant.elastance_ventricles


def model_of(base: Model, s: Settings) -> Model:
    """``base`` with the changes of ``s`` that differ from ``defaults(base)``, in a fixed order."""
    d, m = defaults(base), base
    if s.heart_rate_bpm != d.heart_rate_bpm:
        m = m.with_heart_rate(bpm_to_hz(s.heart_rate_bpm))
    if s.stiffness_factor != d.stiffness_factor:
        m = m.with_stiffening(s.stiffness_factor, [v for v in AORTA if v in base.vessel_names])
    if s.stenosis_vessel != NONE and s.stenosis_percent != 0:
        m = m.with_stenosis(s.stenosis_vessel, s.stenosis_percent)
    if s.valve != NONE:
        if s.valve_lesion not in VALVE_LESIONS:
            raise InputError([Problem("interactive page", "unknown valve lesion", value=str(s.valve_lesion),
                                      allowed=", ".join(VALVE_LESIONS))])
        lesion = m.with_valve_stenosis if s.valve_lesion == "stenosis" else m.with_valve_regurgitation
        m = lesion(s.valve, s.valve_resistance_pa_s_per_ml)
    if s.peripheral_resistance_factor != d.peripheral_resistance_factor:
        m = m.with_peripheral_resistance(s.peripheral_resistance_factor)
    if s.contractility_factor != d.contractility_factor:
        m = m.with_contractility(s.contractility_factor)  # the paper model: refused, with CONTRACTILITY_NOTE's reason
    return m


def stenosis_vessels(base: Model) -> list[str]:
    return [NONE, *base.vessel_names]


def valves() -> list[str]:
    return [NONE, *VALVES]
