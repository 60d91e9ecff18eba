//! The EDA side: the implementation targets and their delay models ([`target`]), the
//! synthesis and place-and-route flows ([`synth`]), the five-pin wrapper ([`wrapper`]), Verilator throughput ([`bench`]), the ceiling a
//! design is measured against ([`ceiling`]), the tools' reports read ([`report`]), what a tool run is handed and
//! ends with ([`run`]), the tool lookup and versions ([`tools`]), the Verilog simulators' builds
//! and runs ([`simulator`]), and the process groups that let an interrupt or a time limit
//! stop the tools they run ([`interrupt`]).

pub mod bench;
pub mod ceiling;
pub mod interrupt;
pub mod report;
pub mod run;
pub mod simulator;
pub mod synth;
pub mod target;
pub mod tools;
pub mod wrapper;
