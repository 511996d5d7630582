#!/usr/bin/env bash
# Peak memory per site of semi-discrete OT at scale (issue 38): `monge sdot --source builtin:cube:1` to N uniform
# random points in the unit cube (python3 `random.Random(38)`, written once into DIR), for each binary given, the
# binaries alternating run by run. Prints, per binary and N, the median over RUNS of the peak RSS (`/usr/bin/time
# -v`, "Maximum resident set size"), the bytes per site it makes and the wall time, and checks that every binary
# reports the same Newton iterations and the same cost to a relative 1e-5. Needs GNU time (`apt-get install -y time`).
# `--args "..."` passes more options to every `monge sdot` (e.g. `--norm max-relative`, the stopping test of issue
# 38's 1e7 run).
# Usage: benches/sdot_memory.sh [--runs R] [--sizes 100000,300000] [--dir DIR] [--args "..."] BINARY [BINARY...]
# Figures: BENCHMARKS.md, 'benches/sdot_memory.sh'.
set -euo pipefail
runs=2
sizes=100000,300000
dir=/tmp/monge-sdot-memory
args=""
while [ $# -gt 0 ]; do
    case "$1" in
        --runs) runs=$2; shift 2 ;;
        --sizes) sizes=$2; shift 2 ;;
        --dir) dir=$2; shift 2 ;;
        --args) args=$2; shift 2 ;;
        *) break ;;
    esac
done
[ $# -ge 1 ] || { echo "usage: $0 [--runs R] [--sizes N,...] [--dir DIR] [--args \"...\"] BINARY [BINARY...]" >&2; exit 2; }
command -v /usr/bin/time >/dev/null || { echo "needs GNU time: apt-get install -y time" >&2; exit 2; }
mkdir -p "$dir"
for n in ${sizes//,/ }; do
    pts="$dir/cube_$n.txt"
    [ -f "$pts" ] || python3 -c "
import random, sys
r = random.Random(38)
with open(sys.argv[1], 'w') as f:
    for _ in range(int(sys.argv[2])):
        f.write('%r %r %r\n' % (r.random(), r.random(), r.random()))
" "$pts" "$n"
    for run in $(seq "$runs"); do
        k=0
        for bin in "$@"; do
            k=$((k + 1))
            /usr/bin/time -v "$bin" sdot --source builtin:cube:1 --target "$pts" $args --json >"$dir/out_${n}_$k.json" \
                2>"$dir/time_${n}_${k}_$run.txt"
        done
    done
    python3 - "$dir" "$n" "$runs" "$@" <<'PY'
import json, re, statistics, sys
d, n, runs, bins = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:]
reports = []
for k, b in enumerate(bins, 1):
    rss, wall = [], []
    for r in range(1, runs + 1):
        t = open(f"{d}/time_{n}_{k}_{r}.txt").read()
        rss.append(int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", t).group(1)))
        m = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (?:(\d+):)?(\d+):([\d.]+)", t)
        wall.append(3600 * int(m.group(1) or 0) + 60 * int(m.group(2)) + float(m.group(3)))
    rep = json.load(open(f"{d}/out_{n}_{k}.json"))
    reports.append(rep)
    med = statistics.median(rss)
    print(f"N={n:>8} {b}: peak RSS {med / 1024:.0f} MiB ({med * 1024 / n:.0f} B/site), "
          f"wall {statistics.median(wall):.1f} s, cost {rep['transport_cost']:.9g}, {rep['newton_iterations']} iterations, "
          f"max relative mass error {rep['residual_max_relative']:.1e}")
# Binaries whose Newton directions differ in rounding (another preconditioner, another summation order) stop at
# slightly different weights: the costs then agree to the solver's tolerance, not to the last digit.
c0 = reports[0]["transport_cost"]
spread = max(abs(r["transport_cost"] - c0) / c0 for r in reports)
same = all(r["newton_iterations"] == reports[0]["newton_iterations"] for r in reports) and spread <= 1e-5
print(f"N={n:>8} same iterations and cost to 1e-5: {same} (largest relative cost difference {spread:.1e})")
PY
done
