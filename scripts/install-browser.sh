#!/usr/bin/env bash
# Install Chromium and its WebDriver from Debian's packages when missing (the interactive page's
# browser test, tests/app/test_browser.py). Not installable here: a warning, and the test skips
# with the reason; under CI=true that is an error (the test fails there instead of skipping).
set -uo pipefail
need=()
[ -x /usr/bin/chromium ] || command -v chromium >/dev/null 2>&1 || need+=(chromium)
[ -x /usr/bin/chromedriver ] || command -v chromedriver >/dev/null 2>&1 || need+=(chromium-driver)
[ ${#need[@]} -eq 0 ] && exit 0
fail() {
  echo "warning: ${need[*]} not installed ($1): the browser test (tests/app/test_browser.py) will skip" >&2
  [ "${CI:-}" = "true" ] && exit 1
  exit 0
}
command -v apt-get >/dev/null 2>&1 || fail "no apt-get: install Chromium and chromedriver by hand"
if [ "$(id -u)" -eq 0 ]; then sudo=""; elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then sudo="sudo"; else
  fail "not root: run 'apt-get install ${need[*]}' as root"; fi
echo "installing from Debian's packages: ${need[*]}"
$sudo apt-get update -qq || fail "apt-get update failed"
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${need[@]}" >/dev/null || fail "apt-get install failed"
