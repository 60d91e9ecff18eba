#!/usr/bin/env bash
# Fuzz the scene parser for a bounded time (default 60 s): `scripts/fuzz-scenes.sh [SECONDS]`.
# Not part of `make test`. Needs the nightly toolchain and cargo-fuzz (installed if missing).
# Seeds are the shipped scenes; new inputs found go to a scratch corpus, crashes to
# fuzz/artifacts/ (the run then fails).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_BUDGET="${1:-60}"
if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "== installing cargo-fuzz"
    cargo install cargo-fuzz --locked
fi
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
cp scenes/*.toml fuzz/corpus/scene_parse/* "$WORK"/ 2>/dev/null || true
echo "== fuzzing the scene parser for ${SECONDS_BUDGET} s"
cargo +nightly fuzz run --fuzz-dir fuzz scene_parse "$WORK" -- \
    -max_total_time="$SECONDS_BUDGET" -max_len=4096 -timeout=10
echo "== no crash in ${SECONDS_BUDGET} s"
