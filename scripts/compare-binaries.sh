#!/usr/bin/env bash
# compare-binaries.sh OLD NEW [OUTDIR]
#
# Proves that two builds of schlick-rtl (e.g. before and after a refactor) write
# bit-for-bit identical outputs. For every configuration in CONFIGS below, each
# binary runs
#   gen     ... --out gen          the whole folder: Verilog, vectors, manifest, kit
#   vectors ... --out vectors.txt  a vectors file (per configuration; mostly hard + a few random)
#   eval --json ...                at a few (c, n) points
# and its stdout, stderr and exit code are kept too. The two result trees are then
# compared file by file (cmp, plus `diff -r` into OUTDIR for anything that differs).
#
# Prints one line per configuration (`same` or `DIFFERS: <files>`) and a summary.
# Exit status: 0 everything identical, 1 something differs (or a command timed out),
# 2 bad usage.
#
# A configuration that a binary refuses (e.g. `--reciprocal table` at a width where the
# table would be too big exits 2) is compared like any other run: it counts as `same`
# when both binaries refuse with the same message and exit code.
#
# Run-dependent content: none is filtered. The manifest holds no time, host or path
# (checked on 0.1.0: two `gen` runs into different folders are identical). gen's
# *stdout* does echo the --out path, so every binary runs in its own folder with
# relative paths (`--out gen`), which makes that text comparable too.
#
# Results live in OUTDIR/{old,new}/<config>/ when OUTDIR is given (kept), else in a
# mktemp folder removed at exit. OLD and NEW run in parallel for each configuration.
# Environment: CMD_TIMEOUT (seconds per command, default 300).
set -euo pipefail

usage() {
    echo "usage: $0 OLD NEW [OUTDIR]" >&2
    echo "  OLD, NEW: two schlick-rtl executables; OUTDIR: keep the outputs there" >&2
    exit 2
}

[[ $# -eq 2 || $# -eq 3 ]] || usage
[[ $1 == -h || $1 == --help ]] && usage

abs_exe() { # the absolute path of an executable file, or fail with usage
    local p=$1
    [[ $p == */* ]] || p=$(command -v -- "$p" || true)
    if [[ -z $p || ! -f $p || ! -x $p ]]; then
        echo "error: not an executable: $1" >&2
        usage
    fi
    echo "$(cd "$(dirname -- "$p")" && pwd)/$(basename -- "$p")"
}
OLD=$(abs_exe "$1")
NEW=$(abs_exe "$2")
CMD_TIMEOUT=${CMD_TIMEOUT:-300}

if [[ $# -eq 3 ]]; then
    mkdir -p -- "$3"
    WORK=$(cd -- "$3" && pwd)
    rm -rf -- "$WORK/old" "$WORK/new" "$WORK/diffs"
else
    WORK=$(mktemp -d "${TMPDIR:-/tmp}/compare-binaries.XXXXXX")
    trap 'rm -rf -- "$WORK"' EXIT
fi
mkdir -p "$WORK/old" "$WORK/new" "$WORK/diffs"

# One configuration a line: NAME | MODEL ARGS | GEN-ONLY ARGS | GEN SELECTION | VECTORS SELECTION
#   MODEL ARGS go to gen, vectors and eval; GEN-ONLY ARGS to gen alone (eval and vectors
#   don't take --coef const, --interface, --top). The selections pick the vectors of gen and
#   of vectors; empty means gen's default (the hard cases) and `--random 12 --seed 5`.
# Kept small: the hard cases grow with the reciprocal table (table_bits, and the table
# method's big tables) times the exponents of n_max -- W=16 at the defaults is ~110k vectors
# and ~4 s per command, `--reciprocal table` at W=32 takes minutes -- so most variants use
# a small --n-max or --override table_bits. `--coef const` also slows with W (~5 s at W=16,
# ~20 s at W=24, minutes at W=32), so it is only tried at W=8 and W=12.
CONFIGS=(
    "default                 |  |  |  | "
    "w7-up5k-digit-b16       | --bits 7 --target up5k --reciprocal digit --output binary16 |  |  | "
    "w7-gates-table-b16      | --bits 7 --target gates --reciprocal table --output binary16 |  |  | "
    "w7-printed-float-min    | --bits 7 --form printed --output float --pipeline min |  | --exhaustive --n 1,2,100,1023 | --exhaustive"
    "w8-ecp5-table-float     | --bits 8 --target ecp5 --reciprocal table --output float |  |  | "
    "w8-coefconst-axis       | --bits 8 --n-max 255 | --coef const --coef-value 3.5 --interface axis --top my_unit |  | "
    "w12-gates-table-b16-pr  | --bits 12 --target gates --reciprocal table --output binary16 --form printed --n-max 511 |  |  | "
    "w12-ecp5-b32-coefn      | --bits 12 --target ecp5 --output binary32 --n-max 255 | --coef const --coef-n 50 | --random 20 --seed 9 | --hard"
    "w16-up5k-table-b16      | --target up5k --reciprocal table --output binary16 --n-max 3 |  |  | "
    "w16-digit-float-min     | --bits 16 --reciprocal digit --output float --pipeline min --n-max 255 |  |  | "
    "w16-ecp5-mhz            | --target ecp5 --target-mhz 120 --n-max 31 |  |  | --exhaustive --n 1,31"
    "w16-nfrac4              | --n-max 15 --n-frac-bits 4 |  |  | "
    "w16-override            | --n-max 300 --override scale_frac=20 --override table_bits=8 |  |  | "
    "w16-table-fixed-refuse  | --reciprocal table --output fixed |  |  | "
    "w24-ecp5-printed-digit  | --bits 24 --target ecp5 --form printed --reciprocal digit --n-max 255 |  |  | "
    "w24-gates-float-newton2 | --bits 24 --target gates --output float --override newton_steps=2 --n-max 127 |  |  | "
    "w32-up5k-b32            | --bits 32 --target up5k --output binary32 --n-max 63 |  | --random 30 --seed 2 | "
    "w32-gates-fixed-min     | --bits 32 --target gates --pipeline min --n-frac-bits 2 |  |  | "
    "w32-hx8k-b16-axis       | --bits 32 --output binary16 --n-max 100 | --interface axis --top u32 |  | "
)

trim() { local s=$1; s=${s#"${s%%[![:space:]]*}"}; s=${s%"${s##*[![:space:]]}"}; printf '%s' "$s"; }

# run NAME CMD...: run CMD in the current folder; keep NAME.stdout, NAME.stderr, NAME.rc
run() {
    local name=$1 rc=0
    shift
    timeout "$CMD_TIMEOUT" "$@" >"$name.stdout" 2>"$name.stderr" || rc=$?
    echo "$rc" >"$name.rc"
}

# side BIN DIR: every command of the current configuration, with BIN, inside DIR
side() {
    local bin=$1 dir=$2 nmax n1 n2
    mkdir -p "$dir"
    cd "$dir"
    run gen "$bin" gen "${model[@]}" "${genonly[@]}" "${gensel[@]}" --out gen
    run vectors "$bin" vectors "${model[@]}" "${vecsel[@]}" --out vectors.txt
    # n = 100 and n = 7 need n_max that large; below that take n_max itself
    nmax=1023
    [[ " ${model[*]} " =~ \ --n-max\ ([0-9]+)\  ]] && nmax=${BASH_REMATCH[1]}
    n1=$((nmax < 100 ? nmax : 100))
    n2=$((nmax < 7 ? nmax : 7))
    run eval-c0.9-n$n1 "$bin" eval --json "${model[@]}" --c 0.9 --n "$n1"
    run eval-c0.3-n$n2 "$bin" eval --json "${model[@]}" --c 0.3 --n "$n2"
    run eval-c1-n1 "$bin" eval --json "${model[@]}" --c 1 --n 1
}

# differing A B: print the paths (relative) that differ between trees A and B
differing() {
    local a=$1 b=$2 p
    {
        (cd "$a" && find . -mindepth 1 -printf '%P\n')
        (cd "$b" && find . -mindepth 1 -printf '%P\n')
    } | sort -u | while IFS= read -r p; do
        if [[ -d $a/$p && -d $b/$p ]]; then
            continue
        elif [[ ! -e $a/$p ]]; then
            echo "$p(only-new)"
        elif [[ ! -e $b/$p ]]; then
            echo "$p(only-old)"
        elif ! cmp -s -- "$a/$p" "$b/$p"; then
            echo "$p"
        fi
    done
}

start=$SECONDS
total=0
bad=0
for entry in "${CONFIGS[@]}"; do
    IFS='|' read -r name m g s v <<<"$entry"
    name=$(trim "$name")
    read -r -a model <<<"$m"
    read -r -a genonly <<<"$g"
    read -r -a gensel <<<"$s"
    read -r -a vecsel <<<"${v:-}"
    [[ ${#vecsel[@]} -gt 0 ]] || vecsel=(--random 12 --seed 5)
    t0=$SECONDS
    (side "$OLD" "$WORK/old/$name") &
    pid_old=$!
    (side "$NEW" "$WORK/new/$name") &
    pid_new=$!
    wait "$pid_old"
    wait "$pid_new"
    total=$((total + 1))
    files=$(differing "$WORK/old/$name" "$WORK/new/$name" | tr '\n' ' ')
    # how the runs ended, e.g. "gen=0": refusals show as exit 2
    rc_gen=$(cat "$WORK/old/$name/gen.rc")
    # a command killed by the timeout proves nothing, even when both sides match
    timedout=$(cd "$WORK" && grep -lxE '124|137|143' old/"$name"/*.rc new/"$name"/*.rc 2>/dev/null | tr '\n' ' ' || true)
    if [[ -n $timedout ]]; then
        status="TIMEOUT (after ${CMD_TIMEOUT}s): ${timedout% }${files:+; DIFFERS: ${files% }}"
        bad=$((bad + 1))
    elif [[ -z $files ]]; then
        status=same
    else
        status="DIFFERS: ${files% }"
        bad=$((bad + 1))
        diff -r "$WORK/old/$name" "$WORK/new/$name" 2>&1 | head -c 200000 >"$WORK/diffs/$name.diff" || true
    fi
    printf '%-24s %-8s %s\n' "$name" "(gen=$rc_gen, $((SECONDS - t0))s)" "$status"
done

if ((bad == 0)); then
    echo "summary: all $total configurations identical ($((SECONDS - start))s)"
    exit 0
fi
echo "summary: $bad of $total configurations DIFFER or timed out ($((SECONDS - start))s)${3:+; diffs in $WORK/diffs}"
exit 1
