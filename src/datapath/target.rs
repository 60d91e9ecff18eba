//! The devices a design can be scheduled and measured for, by name: the identity the
//! configuration, the schedule and the files carry. What each device holds, how its tools
//! run and its delays live in [`crate::eda::target`].

use crate::error::InputError;
use serde::{Deserialize, Serialize};

/// A device (or the gate-level proxy) that designs are synthesized for.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    schemars::JsonSchema,
    Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// iCE40 HX8K, package ct256 (the default).
    #[default]
    Hx8k,
    /// iCE40 UltraPlus 5K, package sg48, with its SB_MAC16 DSP blocks.
    Up5k,
    /// Lattice ECP5-85F, package CABGA381.
    Ecp5,
    /// Gowin GW1NR-9 (GW1NR-LV9QN88PC6/I5, the Tang Nano 9K's part).
    Gw1n9,
    /// Gowin GW2A-18 (GW2A-LV18PG256C8/I7, the Tang Primer 20K's part).
    Gw2a18,
    /// Lattice Nexus LIFCL-40 (CrossLink-NX, LIFCL-40-9BG400C).
    Nexus40,
    /// Generic gates (ASIC proxy).
    Gates,
}

impl Target {
    /// Every target, in report order.
    pub const ALL: [Target; 7] = [
        Target::Hx8k,
        Target::Up5k,
        Target::Ecp5,
        Target::Gw1n9,
        Target::Gw2a18,
        Target::Nexus40,
        Target::Gates,
    ];

    /// The name used on the command line, in files and in tables.
    pub fn name(self) -> &'static str {
        match self {
            Target::Hx8k => "hx8k",
            Target::Up5k => "up5k",
            Target::Ecp5 => "ecp5",
            Target::Gw1n9 => "gw1n9",
            Target::Gw2a18 => "gw2a18",
            Target::Nexus40 => "nexus40",
            Target::Gates => "gates",
        }
    }

    /// Every target's name, as a list for messages: `hx8k, up5k, … or gates`.
    pub fn names_list() -> String {
        let names: Vec<&str> = Target::ALL.iter().map(|t| t.name()).collect();
        let (last, rest) = names.split_last().expect("targets");
        format!("{} or {last}", rest.join(", "))
    }

    /// Parses one target name.
    pub fn parse(text: &str) -> Result<Target, InputError> {
        Target::ALL
            .into_iter()
            .find(|t| t.name() == text.trim())
            .ok_or_else(|| InputError::new("--target", text, Target::names_list()))
    }
}

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
