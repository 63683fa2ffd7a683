#!/usr/bin/env bash
# Install hemospice with `pip install .` into a new virtual environment outside the repository,
# then run `hemospice simulate` from an empty folder and check the results set it writes; the shipped
# scenarios and cohorts by name (`hemospice scenarios`, `hemospice compare carotid_stenosis_70`), the
# missing studies and serve extras named before any work, the maintenance commands refused.
#   bash scripts/check-install.sh            (make check-install; a CI step)
#   bash scripts/check-install.sh --lowest   the lowest supported versions of the dependencies
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
PYTHON="${PYTHON:-python3}"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
PINS=()
if [[ "${1:-}" == "--lowest" ]]; then
    # the floors of pyproject.toml, tested together
    PINS=("numpy==2.0.0" "scipy==1.13.0" "matplotlib==3.8.4" "PySpice==1.5" "pandas==2.2.2")
fi
"$PYTHON" -m venv "$WORK/venv"
# from a source archive (sdist), as a package index would ship it: MANIFEST.in and setup.py
# must carry the data into the wheel
"$WORK/venv/bin/python" -m pip install -q --disable-pip-version-check "setuptools>=61"
(cd "$ROOT" && "$WORK/venv/bin/python" setup.py -q sdist -d "$WORK/dist" > "$WORK/sdist.log" 2>&1) \
    || { tail "$WORK/sdist.log" >&2; exit 1; }
rm -rf "$ROOT/hemospice.egg-info"
"$WORK/venv/bin/python" -m pip install -q --disable-pip-version-check "$WORK"/dist/hemospice-*.tar.gz "${PINS[@]}"
"$WORK/venv/bin/python" -m pip list --disable-pip-version-check 2>/dev/null \
    | grep -Ei '^(numpy|scipy|matplotlib|pyspice|pandas|hemospice) ' | tr -s ' ' | paste -sd ';' -
mkdir "$WORK/empty"
cd "$WORK/empty"
"$WORK/venv/bin/hemospice" simulate
for f in summary.json waveforms.csv deck.cir ngspice.log right_ventricle.png left_ventricle.png \
         ascending_aorta.png pressure_path.png terminal_flows.png; do
    test -s "results/$f" || { echo "check-install: results/$f missing or empty" >&2; exit 1; }
done
"$WORK/venv/bin/hemospice" simulate --model physiological --results results-physiological --no-figures > /dev/null
test -s results-physiological/summary.json || { echo "check-install: no physiological results" >&2; exit 1; }
"$WORK/venv/bin/hemospice" scenarios > "$WORK/scenarios.txt"
for name in carotid_stenosis_70 tachycardia healthy_adults paper_spread sensitivity_physiological; do
    grep -q "^  $name " "$WORK/scenarios.txt" || { echo "check-install: hemospice scenarios lacks $name" >&2; exit 1; }
done
"$WORK/venv/bin/hemospice" compare carotid_stenosis_70 --no-figures > "$WORK/compare.txt"
test -s results/compare/carotid_stenosis_70/comparison.csv || { echo "check-install: compare by name wrote nothing" >&2; exit 1; }
"$WORK/venv/bin/hemospice" generate --data adan56 --model physiological -o "$WORK/adan56.cir" > /dev/null  # a shipped tree by name
grep -q "^\* 77 vessels" "$WORK/adan56.cir" || { echo "check-install: --data adan56 made no deck of its 77 vessels" >&2; exit 1; }
# without the studies extra (not installed here), and installed: no checkout to rewrite
expect_refusal() {  # expect_refusal MESSAGE COMMAND...: exit 2 with MESSAGE on stderr
    local message="$1"; shift
    local code=0
    "$WORK/venv/bin/hemospice" "$@" > /dev/null 2> "$WORK/refused.txt" || code=$?
    [[ $code == 2 ]] && grep -qF "$message" "$WORK/refused.txt" \
        || { echo "check-install: hemospice $* gave exit $code: $(cat "$WORK/refused.txt")" >&2; exit 1; }
}
if ! "$WORK/venv/bin/python" -c "import pyarrow" 2> /dev/null; then
    expect_refusal "pip install 'hemospice[studies]'" cohort healthy_adults
    echo "check-install: cohort without the studies extra refused before any work (exit 2, the pip line)"
fi
if ! "$WORK/venv/bin/python" -c "import panel" 2> /dev/null; then
    expect_refusal "pip install 'hemospice[serve]'" serve --no-browser
    echo "check-install: serve without the serve extra refused before any work (exit 2, the pip line)"
fi
expect_refusal "is repository maintenance" validate
"$WORK/venv/bin/python" - <<'PY'
import json
from pathlib import Path

import generator as hs
from generator import resources

assert resources.CHECKOUT is None, resources.CHECKOUT  # the installed package, not the repository
assert resources.DIODE_LIBRARY.is_file() and (resources.DATA_DIR / "vessels.csv").is_file()
assert len(list(resources.SCENARIO_DIR.glob("*.toml"))) >= 6
assert (resources.COHORT_DIR / "healthy_adults.toml").is_file(), resources.COHORT_DIR
assert hs.load_scenario("carotid_stenosis_70").sites and hs.load_cohort("healthy_adults").subjects > 0
schema = json.loads(resources.SUMMARY_SCHEMA.read_text())  # shipped as package data
assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema" and "pwv_cf_m_s" in schema["properties"]
s = json.loads(Path("results/summary.json").read_text())
assert s["steady_state"] is True, s["max_beat_change_mmhg"]
assert abs(s["aorta_systolic_mmhg"] - 120) < 3 and abs(s["cardiac_output_ml_s"] - 100) < 3, s
print("installed hemospice", hs.__version__, "from", resources.PACKAGE_DIR)
PY
ngspice -b -r "$WORK/deck.raw" results/deck.cir > "$WORK/deck.log" 2>&1 || { tail "$WORK/deck.log" >&2; exit 1; }
# the results set runs wherever it is copied: diodes.lib lies beside deck.cir
mkdir -p "$WORK/a/b/c" && cp -r results "$WORK/a/b/c/"
ngspice -b -r "$WORK/deep.raw" "$WORK/a/b/c/results/deck.cir" > "$WORK/deep.log" 2>&1 || { tail "$WORK/deep.log" >&2; exit 1; }
[[ "$(ls "$WORK/empty" | tr '\n' ' ')" == "results results-physiological " ]] \
    || { echo "check-install: wrote outside its results folders: $(ls "$WORK/empty")" >&2; exit 1; }
echo "check-install: ok (pip install of the sdist outside the repository; hemospice simulate from an empty folder;"\
     "the shipped scenarios by name)"
