#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Paired runs of two vertexpipe-bench builds: which cases got faster or slower.

    paired_bench.py OLD_BENCH NEW_BENCH [--rounds N] [-- BENCH ARGS...]

Runs the two executables alternately (old, new, new, old, ...) N times with the same arguments
(default: --sections main stages --budget 0.2), reads each run's CSV and prints, per case
(section, workload, ISA, precision, stage row, vertices), the median over rounds of
new / old M vertices per second, with the spread. Alternating keeps the host's clock drift
out of the ratio; a ratio's spread says how far to trust it.
"""
import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile


def run(bench, args):
    with tempfile.NamedTemporaryFile(suffix=".csv", delete=False) as f:
        path = f.name
    try:
        subprocess.run([bench, *args, "--csv", path], check=True, stdout=subprocess.DEVNULL)
        with open(path) as f:
            rows = [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]
    finally:
        os.unlink(path)
    result = {}
    for r in rows:
        if r["ran"] != "1":
            continue
        key = (r["section"], r["workload"], r["isa"], r["precision"], r["label"], r["vertices"],
               r["threads"])
        result[key] = float(r["mvertices_per_s"])
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--rounds", type=int, default=4)
    args, bench_args = parser.parse_known_args()
    bench_args = [a for a in bench_args if a != "--"] or ["--sections", "main", "stages", "--budget", "0.2"]
    ratios = {}
    for round_index in range(args.rounds):
        order = [args.old, args.new] if round_index % 2 == 0 else [args.new, args.old]
        results = {bench: run(bench, bench_args) for bench in order}
        for key, new_speed in results[args.new].items():
            old_speed = results[args.old].get(key)
            if old_speed:
                ratios.setdefault(key, []).append(new_speed / old_speed)
        print(f"round {round_index + 1} of {args.rounds} done", file=sys.stderr)
    print(f"{'section':8s} {'workload':22s} {'isa':9s} {'precision':13s} {'vertices':>9s} "
          f"{'thr':>3s}  {'new/old':>7s} {'min':>6s} {'max':>6s}  stage row")
    for key in sorted(ratios):
        section, workload, isa, precision, label, vertices, threads = key
        r = ratios[key]
        print(f"{section:8s} {workload[:22]:22s} {isa:9s} {precision:13s} {vertices:>9s} "
              f"{threads:>3s}  {statistics.median(r):7.3f} {min(r):6.3f} {max(r):6.3f}  {label}")


if __name__ == "__main__":
    main()
