#!/usr/bin/env bash
# Quantization and remeshing of data/surfaces/* with N points (default 10000), issue 6: times and
# quality figures (Newton iterations, W2^2, manifoldness, angles, Hausdorff distance), one table.
# Usage: benches/sdot_surfaces.sh [N] [LLOYD_STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-10000}
STEPS=${2:-3}
cargo build --release --bin monge >/dev/null
OUT=$(mktemp -d)
printf "%-18s %7s | %9s %6s %12s | %9s %8s %6s %9s %9s %10s\n" surface tris "quant s" newton "W2^2" "remesh s" manifold genus "min ang" "mean ang" "hausdorff"
for f in data/surfaces/*.obj; do
  name=$(basename "$f" .obj)
  q=$(target/release/monge quantize --mesh "$f" -n "$N" --iters "$STEPS" --out "$OUT/q_$name" --json 2>/dev/null || echo '{}')
  r=$(target/release/monge remesh --mesh "$f" -n "$N" --out "$OUT/r_$name" --json 2>/dev/null || echo '{}')
  python3 - "$name" "$q" "$r" <<'PY'
import json, sys
name, q, r = sys.argv[1], json.loads(sys.argv[2] or "{}"), json.loads(sys.argv[3] or "{}")
qq = r.get("quality", {})
newton = "/".join(str(s["newton_iterations"]) for s in q.get("lloyd", [])) + (f"/{q['newton_iterations']}" if q else "")
print(f"{name:<18} {q.get('n_simplices', 0):>7} | {q.get('total_seconds', float('nan')):>9.2f} {newton:>6} {q.get('transport_cost', float('nan')):>12.4e} | "
      f"{r.get('total_seconds', float('nan')):>9.2f} {str(qq.get('manifold', '-')):>8} {str(qq.get('genus', '-')):>6} "
      f"{qq.get('min_angle_degrees', float('nan')):>9.2f} {qq.get('mean_min_angle_degrees', float('nan')):>9.2f} {qq.get('hausdorff_relative', float('nan')):>10.2e}")
PY
done
echo "(hausdorff: two-sided, sampled, over the input's bounding-box diagonal; angles in degrees: smallest, and mean of each triangle's smallest)"
rm -rf "$OUT"
