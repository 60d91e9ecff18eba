//! The result cache under `OUT/cache/`: keys, loading, and which cached results stand.

use crate::eda::synth;
use serde::Deserialize;
use sha2::{Digest, Sha256};
use std::path::Path;

/// Format name written in `sweep.json`; part of every cache key.
pub const SCHEMA: &str = "schlick-rtl sweep v2";

/// A cache key: the SHA-256 of `parts` (each ended by a NUL byte), shortened.
pub(super) fn hash_key(parts: &[&str]) -> String {
    let mut h = Sha256::new();
    for p in parts {
        h.update(p.as_bytes());
        h.update([0u8]);
    }
    crate::datapath::short_hex(&h.finalize())
}

/// A cache entry, if `path` holds one that parses as `T` (a missing or stale file is no entry).
pub(super) fn load_cached<T: for<'de> Deserialize<'de>>(path: &Path) -> Option<T> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

/// Whether a cached result can stand: a measured result is kept, and so is a run stopped at a
/// time limit at least as long as this run's; a tool failure (a crash) is retried.
pub(super) fn usable(
    error: &Option<String>,
    timeout_note: bool,
    kept_limit: u64,
    limit: u64,
) -> bool {
    let error_ok = error
        .as_deref()
        .is_none_or(|e| e.contains(synth::TIMED_OUT) && kept_limit >= limit);
    error_ok && (!timeout_note || kept_limit >= limit)
}
