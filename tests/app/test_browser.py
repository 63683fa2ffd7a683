"""The interactive page in a real browser: ``hemospice serve`` in a subprocess, Debian's Chromium
headless through Selenium and chromedriver. One server and one browser session for the module.

The test moves a control (types into the peripheral resistance's box, which moves its slider),
waits for the new result, reads the systolic pressure from the page and holds it against
``hs.simulate`` of the same model; the browser's console must hold no error. It measures the
times from the change to the first beat drawn and to the steady state drawn, as the browser sees
them (polling the page's status every POLL_S) and as the page itself records them; never asserted.
A normal run writes the screenshot and the times into tmp_path; ``HEMOSPICE_WRITE_DOCS=1`` (``make
screenshot``) writes docs/serve.png and docs/serve-timing.md.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--window-size=1400,1500")
POLL_S = 0.05  # the browser test's own polls cost the 2-core machine's CPU too: not more often
WAIT_S = 120.0  # the longest wait for a result (a loaded machine); a timeout is a failure, never a timing check
FACTOR = 1.5  # the peripheral resistance the test sets
# the page starts the changed model from the state it showed (the base's steady state), simulate from
# the stored periodic state: two steady states, each within the steady criterion (0.1 mmHg a beat)
SYSTOLIC_TOLERANCE_MMHG = 0.5
DEEP = """
function deep(root, sel) { const r = root.querySelector(sel); if (r) return r;
  for (const el of root.querySelectorAll('*')) { if (el.shadowRoot) { const x = deep(el.shadowRoot, sel); if (x) return x; } }
  return null; }
"""

pytestmark = pytest.mark.simulator


def _missing(why: str):
    if os.environ.get("CI") == "true":
        pytest.fail(f"{why} (CI: the browser test must run; .ci/run installs chromium chromium-driver)")
    pytest.skip(f"{why}: run 'bash scripts/install-browser.sh' (Debian: apt-get install chromium chromium-driver)")


@pytest.fixture(scope="module")
def server():
    try:
        from generator.app.server import free_port  # imports Panel
    except ImportError:
        _missing("panel is not installed (pip install 'hemospice[serve]'; the test extra has it)")

    port = free_port()
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "generator", "serve", "--no-browser", "--port", str(port)],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    said = []
    for line in proc.stdout:  # until "hemospice: the interactive page is at http://127.0.0.1:N/ ..."
        said.append(line)
        if "interactive page is at" in line:
            break
    else:
        proc.wait()
        pytest.fail(f"hemospice serve did not start (exit {proc.returncode}):\n{''.join(said)}")
    threading.Thread(target=proc.stdout.read, daemon=True).start()  # its log, drained: a full pipe would stop it
    yield f"http://127.0.0.1:{port}/"
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


@pytest.fixture(scope="module")
def browser():
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        _missing("selenium is not installed (pip install selenium; the test extra has it)")
    for path in (CHROMIUM, CHROMEDRIVER):
        if not (Path(path).exists() or shutil.which(Path(path).name)):
            _missing(f"{path} is not installed")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM if Path(CHROMIUM).exists() else shutil.which("chromium")
    for flag in FLAGS:
        options.add_argument(flag)
    profile = tempfile.mkdtemp(prefix="hemospice-chromium-")
    options.add_argument(f"--user-data-dir={profile}")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER if Path(CHROMEDRIVER).exists()
                                              else shutil.which("chromedriver")), options=options)
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)


def _status(driver) -> dict:
    """The page's status (``#hs-status``: stage, generation, the page's own times); its pane's shadow
    host found once a page (a search of every shadow root takes a good part of a poll)."""
    read = ("const s = arguments[0] && arguments[0].isConnected && arguments[0].shadowRoot ? "
            "arguments[0].shadowRoot.querySelector('#hs-status') : null;"
            "return s ? Object.assign({text: s.textContent}, s.dataset) : null;")
    s = driver.execute_script(read, _HOST.get(driver.session_id))
    if s is None:
        _HOST[driver.session_id] = driver.execute_script(DEEP + "const s = deep(document, '#hs-status');"
                                                         "return s ? s.getRootNode().host : null;")
        s = driver.execute_script(read, _HOST[driver.session_id])
    return s or {}


_HOST: dict = {}


def _wait(driver, done, what: str) -> dict:
    end = time.monotonic() + WAIT_S
    while time.monotonic() < end:
        s = _status(driver)
        if done(s):
            return s
        if s.get("stage") == "error" and what != "the refusal":
            pytest.fail(f"the page shows an error instead of {what}: {_message(driver)}")
        time.sleep(POLL_S)
    pytest.fail(f"the page did not show {what} within {WAIT_S:g} s; its status: {_status(driver)}")


def _message(driver) -> str:
    return driver.execute_script(DEEP + "const a = deep(document, '#hs-message'); return a ? a.textContent : '';")


def _value(driver, name: str) -> float:
    text = driver.execute_script(DEEP + f"const c = deep(document, '#hs-{name}'); return c ? c.dataset.value : null;")
    assert text, f"the page shows no value of {name}"
    return float(text)


def _box(driver, control: str):
    box = driver.execute_script(DEEP + f"const c = deep(document, '.hs-{control}');"
                                "return c ? deep(c.shadowRoot || c, 'input') : null;")
    assert box is not None, f"no input box of the control {control}"
    return box


def _type_into(driver, control: str, text: str) -> None:
    """As a user: click the box, select its text (Ctrl-A), type over it, Enter (the slider follows)."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    _box(driver, control).click()
    (ActionChains(driver).key_down(Keys.CONTROL).send_keys("a").key_up(Keys.CONTROL)
     .send_keys(text).send_keys(Keys.ENTER).perform())


def _severe(driver) -> list[str]:
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]


@pytest.fixture(scope="module")
def change(browser, server):  # the browser first: where it is missing, no server is started
    """Load the page, wait for the base model's steady state, change the peripheral resistance;
    the times from the change (client side: this process's clock around the browser's polls)."""
    browser.get(server)
    base = _wait(browser, lambda s: s.get("stage") == "steady", "the base model's steady state")
    before = _value(browser, "aorta_systolic_mmhg")
    _type_into(browser, "peripheral", f"{FACTOR:g}")
    t0 = time.monotonic()
    first = _wait(browser, lambda s: s.get("generation") != base["generation"] and s.get("stage") in
                  ("transient", "run", "steady"), "a beat of the changed model")
    t_first = time.monotonic() - t0
    steady = _wait(browser, lambda s: s.get("generation") != base["generation"] and s.get("stage") == "steady",
                   "the changed model's steady state")
    t_steady = time.monotonic() - t0
    return {"before": before, "after": _value(browser, "aorta_systolic_mmhg"), "first": first, "steady": steady,
            "box": browser.execute_script("return arguments[0].value", _box(browser, "peripheral")),
            "first_beat_s": t_first, "steady_s": t_steady, "log": _severe(browser)}


def test_a_change_is_drawn_and_matches_simulate(change, browser, tmp_path):
    import generator as hs

    expected = hs.simulate(hs.Model.physiological().with_peripheral_resistance(FACTOR)).summary["aorta_systolic_mmhg"]
    assert change["after"] > change["before"] + 5, change  # a higher resistance raises the pressure
    assert abs(change["after"] - expected) <= SYSTOLIC_TOLERANCE_MMHG, (change["after"], expected)
    assert f"bed resistance x {FACTOR:g} of every bed" in change["steady"]["text"] and change["box"] == f"{FACTOR:g}"
    assert change["log"] == []  # nothing SEVERE in the browser's console while the page loaded and changed
    write_docs = os.environ.get("HEMOSPICE_WRITE_DOCS") == "1"
    out = ROOT / "docs" if write_docs else tmp_path
    browser.save_screenshot(str(out / "serve.png"))
    (out / "serve-timing.md").write_text(_timing(change, expected), encoding="utf-8")
    assert (out / "serve.png").stat().st_size > 10_000


def _timing(c: dict, expected: float) -> str:
    page_first, page_steady = float(c["steady"].get("firstBeatS", "nan")), float(c["steady"].get("steadyS", "nan"))
    return (f"<!-- written by tests/app/test_browser.py (make screenshot) -->\n"
            f"Peripheral resistance x {FACTOR:g} on the physiological model, measured in headless Chromium on this "
            f"machine ({os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} while it ran):\n\n"
            f"| from the change to | seen by the browser | recorded by the page |\n|---|---|---|\n"
            f"| the first new beat drawn (stage `{c['first']['stage']}`) | {c['first_beat_s']:.2f} s | "
            f"{page_first:.2f} s |\n"
            f"| the periodic steady state drawn | {c['steady_s']:.2f} s | {page_steady:.2f} s |\n\n"
            f"Aortic systolic pressure {c['before']:.1f} -> {c['after']:.1f} mmHg on the page; "
            f"`hs.simulate` of the same model: {expected:.1f} mmHg.\n")


def test_bad_input_is_a_message_on_the_page(change, browser):
    _type_into(browser, "peripheral", "11.5")  # beyond the factor's range (0.1 to 10)
    s = _wait(browser, lambda s: s.get("stage") == "error", "the refusal")
    text = _message(browser)
    assert "peripheral resistance" in text and "11.5" in text, text
    assert "Traceback" not in text and "Traceback" not in s["text"]
    assert _severe(browser) == []
