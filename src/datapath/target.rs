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
    /// Generic gates (ASIC proxy).
    Gates,
}

impl Target {
    /// Every target, in report order.
    pub const ALL: [Target; 4] = [Target::Hx8k, Target::Up5k, Target::Ecp5, Target::Gates];

    /// The name used on the command line, in files and in tables.
    pub fn name(self) -> &'static str {
        match self {
            Target::Hx8k => "hx8k",
            Target::Up5k => "up5k",
            Target::Ecp5 => "ecp5",
            Target::Gates => "gates",
        }
    }

    /// Parses one target name.
    pub fn parse(text: &str) -> Result<Target, InputError> {
        Target::ALL
            .into_iter()
            .find(|t| t.name() == text.trim())
            .ok_or_else(|| InputError::new("--target", text, "hx8k, up5k, ecp5 or gates"))
    }
}

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
