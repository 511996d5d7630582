#!/usr/bin/env bash
# The evolving support at the paper's resolution (issue 36): `monge spacetime --method evolving` (the active set,
# `transport/src/spacetime/active.rs`) against the default (`auto`: Solver A with its multilevel start on the box),
# methods alternating run by run, on three cases written once into DIR (python3's standard library only):
#   bump32   a bump (1 - r^2/R^2)^2, R = 0.15, moved 16 cells on 32 x 64^2 (W2^2 = 0.0625)
#   disk64   the same bump moved 32 cells on 64 x 128^2 (W2^2 = 0.0625)
#   gauss64  Gaussians (sigma 0.08) moved by (0.25, 0.2) on 64 x 128^2 (W2^2 = 0.1025 without the box's cut)
# Prints per case and method the median wall seconds over RUNS, W2^2, its difference from auto's, the support's
# cells, the solves and the Douglas-Rachford iterations, and the time ratio evolving / auto. With
# `--descent`, the paper's descent (`--method evolving-descent`) runs once on bump32 too (about 400 s).
# Usage: benches/spacetime_evolving.sh [--runs R] [--cases bump32,disk64,gauss64] [--descent] [--dir DIR] [BINARY]
# Figures: BENCHMARKS.md, 'benches/spacetime_evolving.sh'. Measured 2026-12-25, `--runs 3`, 2 cores, nothing else
# running (the paper's descent: the issue's figure, about 400 s for bump32, was not rerun here):
#   case     method             seconds         W2^2   vs auto  support solves  DR_its  x auto
#   bump32   auto                  2.54 6.250690e-02   +0.000%        -      -     100    1.00
#   bump32   evolving              2.63 6.239530e-02   -0.179%     9272      1     100    1.04
#   disk64   auto                 12.57 6.251721e-02   +0.000%        -      -     100    1.00
#   disk64   evolving             30.69 6.249079e-02   -0.042%    70566      2     200    2.44
#   gauss64  auto                 22.42 1.024300e-01   +0.000%        -      -     100    1.00
#   gauss64  evolving             25.92 1.024300e-01   +0.000%   332764      1     100    1.16
set -euo pipefail
runs=1
cases=bump32,disk64,gauss64
descent=0
dir=/tmp/monge-spacetime-evolving
while [ $# -gt 0 ]; do
    case "$1" in
        --runs) runs=$2; shift 2 ;;
        --cases) cases=$2; shift 2 ;;
        --descent) descent=1; shift ;;
        --dir) dir=$2; shift 2 ;;
        *) break ;;
    esac
done
bin=${1:-target/release/monge}
mkdir -p "$dir"
python3 - "$dir" <<'EOF'
import math, struct, sys, os
d = sys.argv[1]
def save(name, n, f):
    path = os.path.join(d, name)
    if os.path.exists(path):
        return
    header = "{'descr': '<f8', 'fortran_order': False, 'shape': (%d, %d), }" % (n, n)
    header += " " * (63 - (10 + len(header)) % 64) + "\n"
    with open(path, "wb") as out:
        out.write(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode())
        for i in range(n):
            x = (i + 0.5) / n
            out.write(struct.pack("<%dd" % n, *(f(x, (j + 0.5) / n) for j in range(n))))
def bump(cx, cy, r=0.15):
    return lambda x, y: max(0.0, 1 - ((x - cx) ** 2 + (y - cy) ** 2) / r ** 2) ** 2
def gauss(cx, cy, s=0.08):
    return lambda x, y: math.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * s * s))
for n in (64, 128):
    save("bump_a%d.npy" % n, n, bump(0.3, 0.5))
    save("bump_b%d.npy" % n, n, bump(0.55, 0.5))
save("gauss_a128.npy", 128, gauss(0.35, 0.4))
save("gauss_b128.npy", 128, gauss(0.6, 0.6))
EOF
args_of() {
    case "$1" in
        bump32) echo "--from $dir/bump_a64.npy --to $dir/bump_b64.npy --frames 32" ;;
        disk64) echo "--from $dir/bump_a128.npy --to $dir/bump_b128.npy --frames 64" ;;
        gauss64) echo "--from $dir/gauss_a128.npy --to $dir/gauss_b128.npy --frames 64" ;;
        *) echo "unknown case $1" >&2; exit 2 ;;
    esac
}
now() { python3 -c "import time; print(time.time())"; }
run_one() {
    local c=$1 m=$2 s
    s=$(now)
    # shellcheck disable=SC2046
    "$bin" spacetime $(args_of "$c") --method "$m" --json >"$dir/${c}_$m.json" 2>/dev/null || true
    python3 -c "import sys, time; print(time.time() - float(sys.argv[1]))" "$s" >>"$dir/${c}_$m.times"
}
printf '%-8s %-17s %8s %12s %9s %8s %6s %7s %7s\n' case method seconds W2^2 "vs auto" support solves DR_its "x auto"
for c in ${cases//,/ }; do
    methods="auto evolving"
    rm -f "$dir/${c}"_*.times
    for run in $(seq "$runs"); do
        for m in $methods; do run_one "$c" "$m"; done
    done
    if [ "$descent" = 1 ] && [ "$c" = bump32 ]; then
        run_one "$c" evolving-descent
        methods="$methods evolving-descent"
    fi
    python3 - "$dir" "$c" $methods <<'EOF2'
import json, statistics, sys
d, c, methods = sys.argv[1], sys.argv[2], sys.argv[3:]
def load(m):
    t = statistics.median(float(x) for x in open(f"{d}/{c}_{m}.times"))
    return t, json.load(open(f"{d}/{c}_{m}.json"))
ta, ra = load("auto")
for m in methods:
    t, r = load(m)
    dash = lambda k: "-" if r.get(k) is None else r[k]
    print("%-8s %-17s %8.2f %12.6e %+8.3f%% %8s %6s %7s %7.2f" % (c, m, t, r["w2_squared"],
          100 * (r["w2_squared"] - ra["w2_squared"]) / ra["w2_squared"], dash("support_cells"),
          dash("support_updates"), r["iterations"], t / ta))
EOF2
done
