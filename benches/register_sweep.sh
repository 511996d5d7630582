#!/usr/bin/env bash
# OT-ICP and ICP (`monge register`, CLI defaults) on data/surfaces, the demo cloud (N samples, default 2000)
# rotated about (1, 2, 3) by 0 to 180 degrees every 15 and shifted by 3% of the diagonal, with and without
# --global: final rotation error (degrees), rms closest-point distance over the bounding-box diagonal,
# iterations and convergence (y/n) of each method (run separately: `error` when the run failed, for OT-ICP a
# failed OT solve), and the seconds of each run.
# Usage: [ANGLES="0 90"] benches/register_sweep.sh [N] [SURFACES...]   (default: spot blub maxplanck_9k)
#
# 2026-12-24, `benches/register_sweep.sh 2000` (2 shared cores, load about 3.5): with --global every one of the
# 39 runs per method recovered the motion: OT-ICP 0.651 / 1.397 / 0.578 degrees (spot / blub / maxplanck_9k;
# OT-ICP's bias for 2000 random samples), rms/diagonal 2.8e-3 / 4.4e-3 / 2.5e-3, 7 iterations, converged, 4-11 s
# (the 24 candidates' OT solves take most of it); ICP 0.043 / 0.019 / 0.120 degrees, rms/diagonal 6e-5 / 4e-5 /
# 1.2e-4, 5-8 iterations, 0.13-0.8 s. Without --global (rerun after the solver's continuation, issue 32, the
# other core idle): no OT solve fails any more; OT-ICP and ICP both find the motion at 0-90 degrees on spot and
# maxplanck_9k and 0-60 on blub (OT-ICP in fewer iterations at the larger angles: spot 90, 17 against 32;
# maxplanck_9k 90, 46 against 60), and beyond that both stop in a wrong pose 120-180 degrees off.
# After the point-to-plane finish (register.rs, refine_tol 3e-2; 2026-12-24, same command, machine loaded): every
# --global OT-ICP run ends 0.000 degrees off with rms/diagonal at most 1e-8 in 4-5 iterations (3-30 s, the
# candidates' OT solves); --global ICP 0.019-0.12 degrees in 7-8 iterations; without --global OT-ICP still finds
# the motion to 90 degrees on spot and maxplanck_9k and to 60 on blub. (The per-angle table of that run was lost
# with its machine; rerun the script for it.)
# 2026-12-25, `benches/register_sweep.sh 2000` (2 shared cores, one other job): with --global, all 39 OT-ICP runs
# end 0.000 degrees off, rms/diagonal at most 1.05e-8, in 4 iterations (spot, maxplanck_9k) or 5 (blub), 2.9-13.6 s;
# ICP 0.043 / 0.019 / 0.120 degrees, rms/diagonal 5.8e-5 / 4.2e-5 / 1.2e-4, 7 / 8 / 5 iterations, 0.18-0.51 s.
# Without --global both methods find the motion at 0-90 degrees on spot and maxplanck_9k and 0-60 on blub (OT-ICP
# 4-15 iterations, ICP 7-60: spot 90, 14 against 32; maxplanck_9k 90, 15 against 60), and beyond that both stop in
# a wrong pose 120-180 degrees off; spot at 15 degrees: OT-ICP 5 iterations, 0.22 s, 0.000 degrees.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-2000}
shift || true
SURFACES=${*:-spot blub maxplanck_9k}
cargo build --release --bin monge >/dev/null
OUT=$(mktemp -d)
printf "%-13s %5s %-6s | %9s %9s %8s %6s | %9s %9s %8s %6s\n" surface angle global "ot err" "ot rms/d" "ot it" "ot s" "icp err" "icp rms/d" "icp it" "icp s"
for name in $SURFACES; do
  f=data/surfaces/$name.obj
  for angle in ${ANGLES:-0 15 30 45 60 75 90 105 120 135 150 165 180}; do
    for global in "" "--global"; do
      # An unconverged run exits 4 after printing its report; a failed one prints nothing.
      ot=$(target/release/monge register --mesh "$f" -n "$N" --demo-angle "$angle" $global --method ot --out "$OUT/r" --force --json 2>/dev/null) || true
      icp=$(target/release/monge register --mesh "$f" -n "$N" --demo-angle "$angle" $global --method icp --out "$OUT/r" --force --json 2>/dev/null) || true
      python3 - "$name" "$angle" "${global:-no}" "$ot" "$icp" <<'PY'
import json, sys
name, angle, glob = sys.argv[1:4]
cols = []
for text in sys.argv[4:6]:
    r = json.loads(text or "{}")
    if not r:
        cols.append(f"{'error':>9} {'':>9} {'':>8} {'':>6}")
        continue
    m = r["methods"][0]
    it = f"{m['iterations']}{'y' if m['converged'] else 'n'}"
    cols.append(f"{m['rotation_error_degrees']:>9.3f} {m['rms_distance'] / r['diagonal']:>9.2e} {it:>8} {m['seconds']:>6.2f}")
print(f"{name:<13} {angle:>5} {glob.replace('--', ''):<6} | {cols[0]} | {cols[1]}")
PY
    done
  done
done
rm -rf "$OUT"
