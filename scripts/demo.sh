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
echo
echo "== scenes: spheres n = 1, 10, 100, 1000 at W=12: exact lobe, model, RTL in Verilator; a width strip"
$BIN render scenes/spheres.toml --bits 12 --eval all --out out/spheres
$BIN render scenes/spheres.toml --bits 6,8,10,12,16 --eval model --out out/strip
echo "images: out/spheres/exact.png out/spheres/model.png out/spheres/rtl.png (identical to model.png),"
echo "        heat-map out/spheres/error_model_vs_exact.png, the design out/spheres/rtl/,"
echo "        summary out/spheres/summary.json, width strip out/strip/strip.png"
echo
echo "== RTL: generated Verilog, bit-exact cycle-accurate co-simulation on Verilator (every c code, W=16),"
echo "   the pipeline cut for the ECP5's clock (--target ecp5, --pipeline auto)"
$BIN gen --bits 16 --target ecp5 --out out/rtl16
$BIN cosim --bits 16 --target ecp5 --exhaustive --n 1,2,1000,1023
echo
echo "== the netlist Yosys maps for the UP5K (SB_MAC16 blocks with their output registers, block RAMs),"
echo "   co-simulated with the cell models Yosys ships"
$BIN cosim --bits 12 --target up5k --netlist --exhaustive --n 1,1023
echo
echo "== where it would be built: W=16 on an ECP5-85F (hard multipliers) beside the pipelined divide"
$BIN synth --design unit --target ecp5 --bits 16
$BIN synth --design pipelined_divide --target ecp5 --bits 16 --no-pnr
echo
echo "== choosing a unit: a float output (relative precision) and a digit-recurrence reciprocal,"
echo "   exhaustive at W=12; the W=16 float unit on the HX8K beside its lone 16x16 multiplier"
$BIN check --bits 12 --exhaustive --reciprocal digit --output float
$BIN eval --bits 16 --c 0.7 --n 20 --output binary16
$BIN synth --design unit --target hx8k --bits 16 --output float
$BIN synth --design multiplier --target hx8k --bits 16
echo
echo "== the lobe beside Phong, Schlick and Gauss"
$BIN compare --n 10,100,1000 --out out/compare
