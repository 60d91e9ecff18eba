#!/usr/bin/env python3
"""Measures the fair ratios at W = 16: on each device, the cheapest faithful unit and the
pipelined divide of its own output format, each with `schlick-rtl synth --json` (median of
three placement seeds), and records every report in docs/measured/fair-w16.json.

tests/suite/fair_ratios.rs checks that each recorded design is still the one the generator
writes (its digest) and that the figures the README and docs/usage.md quote are the recorded
ones, so this is re-run whenever that test says a design changed.

Usage: scripts/measure-fair.py [--jobs N] [--only NAME,...] [--out FILE]

Each row's report is kept in build/measured/NAME.json and reused; `--only` measures the named
rows again and writes the whole record, the other rows from their kept reports.
"""

import argparse
import concurrent.futures
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "schlick-rtl")

# (name, role, synth arguments after `synth --bits 16 --json`). A row's role says what the
# docs quote it as: the unit, the divide of the unit's output format, the naive divide, the
# lone multiplier, or the reciprocal alone.
ROWS = [
    ("gates-poly-binary16", "unit", ["--target", "gates", "--reciprocal", "poly", "--output", "binary16"]),
    ("gates-divide-binary16", "divide", ["--target", "gates", "--design", "pipelined_divide", "--output", "binary16"]),
    ("ecp5-newton-fixed", "unit", ["--target", "ecp5"]),
    ("ecp5-divide-fixed", "divide", ["--target", "ecp5", "--design", "pipelined_divide"]),
    ("ecp5-poly-binary16", "unit", ["--target", "ecp5", "--reciprocal", "poly", "--output", "binary16"]),
    ("ecp5-divide-binary16", "divide", ["--target", "ecp5", "--design", "pipelined_divide", "--output", "binary16"]),
    ("hx8k-table-binary16", "unit", ["--target", "hx8k", "--reciprocal", "table", "--output", "binary16"]),
    ("hx8k-divide-binary16", "divide", ["--target", "hx8k", "--design", "pipelined_divide", "--output", "binary16"]),
    ("hx8k-newton-float", "unit", ["--target", "hx8k", "--output", "float"]),
    ("hx8k-divide-float", "divide", ["--target", "hx8k", "--design", "pipelined_divide", "--output", "float"]),
    ("hx8k-multiplier", "multiplier", ["--target", "hx8k", "--design", "multiplier"]),
    ("up5k-table-binary16", "unit", ["--target", "up5k", "--reciprocal", "table", "--output", "binary16"]),
    ("up5k-divide-binary16", "divide", ["--target", "up5k", "--design", "pipelined_divide", "--output", "binary16"]),
    ("gw2a18-newton-fixed", "unit", ["--target", "gw2a18"]),
    ("gw2a18-divide-fixed", "divide", ["--target", "gw2a18", "--design", "pipelined_divide"]),
    ("gw1n9-newton-fixed", "unit", ["--target", "gw1n9"]),
    ("gw1n9-divide-fixed", "divide", ["--target", "gw1n9", "--design", "pipelined_divide"]),
] + [
    # The naive divide of the float formats, where it routes. (The HX8K float one is left
    # out: its Yosys run did not finish within 900 s, and the binary16 one already needs twice
    # the device.)
    (f"{t}-naive-{o}", "naive", ["--target", t, "--design", "naive_divide", "--output", o])
    for t, o in (("ecp5", "binary16"), ("ecp5", "float"), ("hx8k", "binary16"))
] + [
    # The reciprocal alone (m -> y, 16 bits), per method, beside FloPoCo's in docs/sweep.md.
    (f"{t}-reciprocal-{m}", "reciprocal", ["--target", t, "--design", "reciprocal", "--reciprocal", m])
    for t in ("ecp5", "hx8k")
    for m in ("poly", "multipartite", "newton", "digit")
]


def measure(row, tool_limit, part_dir, again):
    name, role, args = row
    part = os.path.join(part_dir, name + ".json")
    if os.path.exists(part) and name not in again:
        with open(part) as f:
            return json.load(f)
    cmd = [BIN, "synth", "--bits", "16", "--json", "--tool-limit", str(tool_limit)] + args
    out = subprocess.run(cmd, capture_output=True, text=True)
    record = {"name": name, "role": role, "args": ["synth", "--bits", "16", "--json"] + args}
    if out.returncode == 1:
        # The run failed (a tool's time limit, say): recorded as its one error line.
        record["error"] = out.stderr.strip()
    elif out.returncode != 0:
        sys.exit(f"{name}: {' '.join(cmd)} exited {out.returncode}: {out.stderr.strip()}")
    else:
        record["report"] = json.loads(out.stdout)
    with open(part + ".tmp", "w") as f:
        json.dump(record, f, indent=1)
    os.replace(part + ".tmp", part)
    if "report" in record:
        print(f"{name}: fmax {record['report']['fmax_mhz']}  note {record['report']['note']}", flush=True)
    else:
        print(f"{name}: {record['error']}", flush=True)
    return record


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--only", default="")
    p.add_argument("--tool-limit", type=int, default=900)
    p.add_argument("--out", default=os.path.join(ROOT, "docs", "measured", "fair-w16.json"))
    a = p.parse_args()
    again = set(filter(None, a.only.split(",")))
    unknown = again - {r[0] for r in ROWS}
    if unknown:
        sys.exit(f"invalid --only: {', '.join(sorted(unknown))} (legal: the row names in ROWS)")
    part_dir = os.path.join(ROOT, "build", "measured")
    os.makedirs(part_dir, exist_ok=True)
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        records = list(pool.map(lambda r: measure(r, a.tool_limit, part_dir, again), ROWS))
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump({"format": "schlick-rtl-measured", "records": records}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
