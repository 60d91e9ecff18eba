#!/usr/bin/env bash
# Installs the system tools the flows need, only those missing (Debian packages).
set -euo pipefail
need=()
command -v verilator      >/dev/null 2>&1 || need+=(verilator)
command -v iverilog       >/dev/null 2>&1 || need+=(iverilog)
command -v yosys          >/dev/null 2>&1 || need+=(yosys)
command -v nextpnr-ice40  >/dev/null 2>&1 || need+=(nextpnr-ice40)
command -v icepack        >/dev/null 2>&1 || need+=(fpga-icestorm)
# The sweep's PNG plots draw their text with this font (plotters + ab_glyph).
[ -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] || need+=(fonts-dejavu-core)
# The generated kit's cocotb test: Python's venv module, then cocotb in build/venv (ignored).
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need+=(python3-venv)
if [ ${#need[@]} -ne 0 ]; then
  echo "installing: ${need[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq "${need[@]}" >/dev/null
fi
root="$(cd "$(dirname "$0")/.." && pwd)"
if [ ! -x "$root/build/venv/bin/cocotb-config" ]; then
  echo "installing: cocotb (into build/venv)"
  # Not fatal offline: only the kit's cocotb test (tests/kit.rs, `make cocotb`) needs it.
  if ! { python3 -m venv "$root/build/venv" && "$root/build/venv/bin/pip" install -q 'cocotb>=2.0,<3'; }; then
    echo "warning: cocotb could not be installed into build/venv; the kit's cocotb test will fail" >&2
  fi
fi
