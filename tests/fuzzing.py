"""What the fuzz tests share: their fixed budget (HEMOSPICE_FUZZ_EXAMPLES), the words and scalars they
draw, and TOML text of a drawn value."""

import os

from hypothesis import strategies as st

FUZZ_EXAMPLES = int(os.environ.get("HEMOSPICE_FUZZ_EXAMPLES", "60"))


WORDS = ["paper", "consistent", "physiological", "default", "ideal", "asc_aorta", "r_femoral", "x", "", "-1", "0",
         "1e308", "nan", "inf", "3", "1000", "1000000", "r_femoral=2", "=", "a=b", "../../etc/passwd", "/dev/zero",
         "é", "\x00", "--", "1,2,3", "stenosis.r_int_carotid.area_reduction_percent"]


scalars = st.one_of(st.integers(-5, 5000), st.floats(allow_nan=False, allow_infinity=False, width=32),
                    st.booleans(), st.sampled_from(WORDS[:12] + ["aortic", "mitral", "increase", "decrease"]))


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return '"' + str(v).replace("\\", "\\\\").replace('"', '\\"') + '"'
