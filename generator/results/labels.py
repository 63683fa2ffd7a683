"""Readable axis labels of summary keys, their unit read from the name (units are part of names).

    label("aorta_systolic_mmhg")              -> "aortic systolic pressure (mmHg)"
    label("r_int_carotid_flow_ml_s")          -> "r_int_carotid mean flow (ml/s)"
    label("flow_share_percent.brain")         -> "brain share of the output (%)"
    label("stenosis.r_int_carotid.area_reduction_percent") -> "stenosis r_int_carotid: area reduction (%)"

The unit is the longest of ``UNITS`` that ends the key; the words are ``WORDS`` for the rest, or
for a site's key (``<site>_mean_mmhg``, ``<site>_flow_ml_s``, ``vessels.<site>.pulse_mmhg``) the
site's name and ``SITE_WORDS``, or else that rest with its underscores as spaces. A dotted key is a
path: its parts before the last name what the quantity belongs to.
"""

from __future__ import annotations

# the end of a name -> its unit as printed (longest first where one ends another)
UNITS = {
    "_mmhg_s_per_ml": "mmHg s/ml",
    "_mmhg_s": "mmHg s",
    "_ml_s": "ml/s",
    "_m_s": "m/s",
    "_mmhg": "mmHg",
    "_ml": "ml",
    "_cm2": "cm²",
    "_cm": "cm",
    "_mpa": "MPa",
    "_hz": "Hz",
    "_percent": "%",
    "_years": "years",
    "_deg": "deg",
    "_s": "s",
}
# summary keys (without their unit) -> words
WORDS = {
    "aorta_systolic": "aortic systolic pressure",
    "aorta_diastolic": "aortic diastolic pressure",
    "aorta_mean": "aortic mean pressure",
    "aortic_root_systolic": "aortic root systolic pressure",
    "aortic_root_diastolic": "aortic root diastolic pressure",
    "aortic_root_mean": "aortic root mean pressure",
    "aortic_root_pulse": "central (aortic root) pulse pressure",
    "lv_max": "peak left ventricular pressure",
    "lv_min": "lowest left ventricular pressure",
    "rv_max": "peak right ventricular pressure",
    "rv_min": "lowest right ventricular pressure",
    "cardiac_output": "cardiac output",
    "right_cardiac_output": "right cardiac output",
    "stroke_volume": "stroke volume",
    "heart_rate": "heart rate",
    "pwv_cf": "carotid-femoral pulse wave velocity",
    "lv_ejection_fraction": "left ventricular ejection fraction",
    "lv_edv": "left ventricular end-diastolic volume",
    "rv_edv": "right ventricular end-diastolic volume",
    "peak_aortic_flow": "peak aortic flow",
    "ejection_time": "ejection time",
    "age": "age",
    "beats_simulated": "beats simulated",
    "area_reduction": "area reduction",
    "stressed_volume": "stressed volume",
}
SITE_WORDS = {"mean_mmhg": "mean pressure", "flow_ml_s": "mean flow", "pulse_mmhg": "pulse pressure",
              "systolic_mmhg": "systolic pressure", "diastolic_mmhg": "diastolic pressure",
              "mean_flow_ml_s": "mean flow"}
# a key of a dict of the summary, by the dict -> how its entries read (``{}`` is the entry)
DICT_WORDS = {"flow_share_percent": "{} share of the output", "terminal_bed_flow_ml_s": "{} mean flow",
              "bed_flow_ml_s": "{} bed mean flow"}


def unit_of(key: str) -> str:
    """The unit the key's name ends with ("" for a number without one, such as a fraction); of a
    dotted key, its last part's, or the dict's it is an entry of (``flow_share_percent.brain``: %)."""
    for name in reversed(key.split(".")):
        for end in sorted(UNITS, key=len, reverse=True):
            if name.endswith(end):
                return UNITS[end]
    return ""


def words(key: str) -> str:
    """The key in words, without its unit."""
    parts = key.split(".")
    if len(parts) == 2 and parts[0] in DICT_WORDS:
        return DICT_WORDS[parts[0]].format(parts[1])
    if len(parts) == 3 and parts[0] == "vessels":
        return f"{parts[1]} {SITE_WORDS.get(parts[2], parts[2].replace('_', ' '))}"
    name, owner = parts[-1], " ".join(parts[:-1])
    unit_end = next((e for e in sorted(UNITS, key=len, reverse=True) if name.endswith(e)), "")
    stem = name[: len(name) - len(unit_end)]
    site_end = next((e for e in sorted(SITE_WORDS, key=len, reverse=True) if name.endswith("_" + e)), None)
    if stem in WORDS:
        text = WORDS[stem]
    elif site_end is not None:  # <site>_mean_mmhg, <site>_flow_ml_s: a sweep's site columns
        text = f"{name[: -len(site_end) - 1]} {SITE_WORDS[site_end]}"
    else:  # the name's words; a bracketed vessel (stiffening_factor[thoracic_aorta]) as it is
        head, bracket, rest = stem.partition("[")
        text = head.replace("_", " ") + bracket + rest
    return f"{owner}: {text}" if owner else text


def label(key: str) -> str:
    """An axis label: the key in words and its unit in parentheses (none for a pure number)."""
    unit = unit_of(key)
    text = words(key)
    return f"{text} ({unit})" if unit else text


def plain_axis(ax) -> None:
    """Tick labels without an offset or a multiplier ("+1.356e1" on the axis): the values as they are."""
    from matplotlib.ticker import ScalarFormatter

    for axis in (ax.xaxis, ax.yaxis):
        if isinstance(axis.get_major_formatter(), ScalarFormatter):
            fmt = ScalarFormatter(useOffset=False)
            fmt.set_scientific(False)
            axis.set_major_formatter(fmt)


def setting(key: str, value: float) -> str:
    """A value of the key in words: "heart rate = 1.5 Hz", "stenosis r_int_carotid: area reduction = 70 %"."""
    unit = unit_of(key)
    return f"{words(key)} = {value:g}" + (f" {unit}" if unit else "")
