#!/usr/bin/env bash
# Install ngspice (with libngspice for PySpice) and gnucap from Debian's packages when missing.
set -euo pipefail
need=()
command -v ngspice >/dev/null 2>&1 || need+=(ngspice)
[ -e /usr/lib/x86_64-linux-gnu/libngspice.so.0 ] || [ -e /usr/lib/aarch64-linux-gnu/libngspice.so.0 ] \
  || ldconfig -p 2>/dev/null | grep -q 'libngspice.so.0' || need+=(libngspice0)
command -v gnucap >/dev/null 2>&1 || need+=(gnucap)
[ ${#need[@]} -eq 0 ] && exit 0
echo "installing from Debian's packages: ${need[*]}"
if [ "$(id -u)" -eq 0 ]; then sudo=""; elif command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
  echo "error: ${need[*]} missing and not root: run 'apt-get install ${need[*]}' as root" >&2; exit 1; fi
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${need[@]}" >/dev/null
