//! What the unit must guarantee and its proof: the contract checks ([`contract`]), the
//! energy bounds ([`energy`]), the test vectors ([`vectors`]), the co-simulation of the
//! generated Verilog or VHDL ([`cosim`]), of the netlist Yosys maps for a target
//! ([`netlist`]) and the standalone verification kit ([`kit`], its VHDL half [`kit_vhdl`]).

pub mod contract;
pub mod cosim;
pub mod energy;
pub mod fusesoc;
pub mod kit;
pub mod kit_vhdl;
pub mod netlist;
pub mod vectors;
