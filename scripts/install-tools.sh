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
if [ ${#need[@]} -eq 0 ]; then
  exit 0
fi
echo "installing: ${need[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq "${need[@]}" >/dev/null
