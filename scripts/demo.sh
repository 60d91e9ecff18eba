#!/usr/bin/env bash
# The flagship flow: what the tool computes, the contract it proves, at the default width.
set -euo pipefail
BIN=target/release/schlick-rtl
echo "== normalization: closed form vs quadrature, the article's fit, the unit's coefficient"
$BIN coef --n 2,10,100,1000 --bits 12
echo
echo "== one input, stage by stage"
$BIN eval --c 0.95 --n 100 --bits 16
echo
echo "== accuracy contract and energy, exhaustive at W=16"
$BIN check --bits 16 --exhaustive
