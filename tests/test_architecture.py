"""The layout: imports run one way (import-linter's layers contract in pyproject.toml), every
package is in the contract and in docs/architecture.md, and ``import generator`` is cheap."""

import re
import subprocess
import sys
import tomllib
from pathlib import Path

from conftest import ROOT

PACKAGES = sorted(p.parent.name for p in (ROOT / "generator").glob("*/__init__.py"))


def test_imports_only_run_down_the_layers():
    exe = Path(sys.executable).parent / "lint-imports"
    proc = subprocess.run([str(exe), "--config", str(ROOT / "pyproject.toml")], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    assert "2 kept, 0 broken" in proc.stdout


def test_every_package_is_a_layer_and_documented():
    layers = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"][0]["layers"]
    named = {part.strip() for layer in layers for part in layer.split("|")}
    doc = (ROOT / "docs" / "architecture.md").read_text()
    assert len(PACKAGES) >= 7
    for package in PACKAGES:
        assert f"generator.{package}" in named, package
        assert f"generator/{package}/" in doc, package


def test_import_generator_loads_no_heavy_module():
    code = ("import sys, generator as hs; hs.Model; "
            "print(' '.join(m for m in ('matplotlib', 'scipy', 'PySpice', 'pandas', 'fcntl') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == ""


# a model's name or kind tested outside the variants (generator/model/variants.py): what the variant
# classes are for. Conventions ("paper", "consistent") are units, tested in units.py only.
NAME_TEST = re.compile(r"""(?<!\w)kind\s*[!=]=|(?:==|!=)\s*["'](?:paper|physiological|consistent)["']|"""
                       r"""["'](?:paper|physiological|consistent)["']\s*(?:==|!=|(?:not\s+)?in\b)|"""
                       r"""\bin\s*[(\[{]\s*["'](?:paper|physiological)["']|\.get\(\s*["']model["']\s*,\s*["']""")


def test_no_model_name_is_tested_outside_the_variants():
    # variants.py: the variants; units.py: the conventions; csvschema.py: a column's type (str, int, float)
    allowed = {ROOT / "generator" / "model" / "variants.py", ROOT / "generator" / "model" / "units.py",
               ROOT / "generator" / "io" / "csvschema.py"}
    hits = []
    for path in sorted((ROOT / "generator").rglob("*.py")):
        if path in allowed:
            continue
        for n, line in enumerate(path.read_text().splitlines(), start=1):
            code = line.split("#", 1)[0]
            if NAME_TEST.search(code) and "e.kind" not in code:  # e.kind: a SPICE element's letter
                hits.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not hits, "\n".join(hits)


def test_the_name_test_finds_what_it_names():
    for bad in ('if model.kind == "physiological":', "if kind != 'paper':", 'x = "consistent" == c',
                'if "physiological" in names:', 'if m in ("paper", "physiological"):', 'base.get("model", "paper")'):
        assert NAME_TEST.search(bad), bad
    for fine in ('convention = "paper"', 'if e.kind in "RLC":', 'Model.named("physiological")'):
        assert not NAME_TEST.search(fine), fine


def test_every_module_is_named_in_the_architecture_doc():
    doc = (ROOT / "docs" / "architecture.md").read_text()
    missing = [str(p.relative_to(ROOT)) for p in sorted((ROOT / "generator").rglob("*.py"))
               if p.name != "__init__.py" and "_resources" not in p.parts
               and not re.search(rf"`{re.escape(p.stem)}`|\b{re.escape(p.stem)}\.py|`{re.escape(p.stem)}[ .(:]", doc)]
    assert not missing, missing


MAX_FUNCTION_LINES = 80  # issue 20: a function a reader can hold in view
MAX_MODULE_LINES = 500


def test_no_function_over_80_lines_and_no_module_over_500():
    import ast

    long_functions, long_modules = [], []
    for path in sorted((ROOT / "generator").rglob("*.py")):
        text = path.read_text()
        if len(text.splitlines()) > MAX_MODULE_LINES:
            long_modules.append(f"{path.relative_to(ROOT)}: {len(text.splitlines())} lines")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    long_functions.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name}: {n} lines")
    assert not long_functions and not long_modules, long_functions + long_modules
