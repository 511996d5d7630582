#!/usr/bin/env bash
# `monge sdot` on the inputs where Algorithm 1 alone gives up (issue 32): the stages the continuation took, its
# Newton iterations and seconds, against BASE (another build of monge, e.g. an older checkout's
# target/release/monge) on the same inputs, alternated. Inputs are made here from data/surfaces.
# Usage: benches/sdot_hard_inputs.sh [BASE_BINARY]
#
# 2026-12-24, this 2-core machine (the other core busy with a build; figures are single runs):
#   case                          base                        this build
#   torus -> samples +(600,0,0)   error: empty cells at psi0  similarity, 4 Newton iterations, 0.53 s
#     (about 95 diameters; +(150,-80,40), about 27, the same: 4 iterations, 0.57 s)
#   torus -> samples x0.01, x100  error                       similarity, 4 iterations, 0.44 s
#   torus -> cluster 1e-6 wide    error                       similarity, 4 iterations, 0.59 s
#   spot -> 2000 vertices rot 45  error: 414 empty cells      homotopy (~165 stages), 460 iterations, 32 s
#   maxplanck_9k -> rot 90        error: no damping step      homotopy, 135 iterations, 12.7 s
#   torus exp-y:15 / exp-y:20     error: no damping step      density (3 stages), 61 / 87 iterations, ~6 s
#   torus, per-vertex density 1e6 direct, 111 iterations      direct, 111 iterations (unchanged)
set -euo pipefail
cd "$(dirname "$0")/.."
BASE=${1:-}
cargo build --release --bin monge >/dev/null
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
python3 - "$OUT" <<'PY'
import math, random, sys
out = sys.argv[1]
random.seed(1)
torus = []
for _ in range(2000):
    a, b = random.random() * 2 * math.pi, random.random() * 2 * math.pi
    torus.append([(2 + math.cos(b)) * math.cos(a), (2 + math.cos(b)) * math.sin(a), math.sin(b)])
def write(name, pts):
    open(f"{out}/{name}.txt", "w").write("".join(f"{p[0]} {p[1]} {p[2]}\n" for p in pts))
write("torus", torus)
write("torus_far", [[p[0] + 600, p[1], p[2]] for p in torus])
write("torus_small", [[0.01 * p[0] + 5, 0.01 * p[1], 0.01 * p[2]] for p in torus])
write("torus_big", [[100 * x for x in p] for p in torus])
write("torus_cluster", [[1 + 1e-6 * p[0], 1e-6 * p[1], 1e-6 * p[2]] for p in torus])
def rotated(mesh, degrees, name):
    v = [list(map(float, l.split()[1:4])) for l in open(f"data/surfaces/{mesh}.obj") if l.startswith("v ")]
    pts = random.sample(v, 2000)
    c = [sum(p[k] for p in pts) / len(pts) for k in range(3)]
    u = [k / math.sqrt(14) for k in (1, 2, 3)]
    t = math.radians(degrees)
    def rot(x):
        d = sum(u[k] * x[k] for k in range(3))
        cr = [u[1] * x[2] - u[2] * x[1], u[2] * x[0] - u[0] * x[2], u[0] * x[1] - u[1] * x[0]]
        return [x[k] * math.cos(t) + cr[k] * math.sin(t) + u[k] * d * (1 - math.cos(t)) for k in range(3)]
    write(name, [[q + c[k] for k, q in enumerate(rot([p[k] - c[k] for k in range(3)]))] for p in pts])
rotated("spot", 45, "spot45")
rotated("maxplanck_9k", 90, "maxplanck90")
PY
run() {
  local bin=$1 label=$2; shift 2
  local r
  r=$("$bin" sdot "$@" --json 2>/dev/null || echo '{}')
  python3 - "$label" "$r" <<'PY'
import json, sys
label, r = sys.argv[1], json.loads(sys.argv[2] or "{}")
if not r:
    print(f"  {label:<6} error"); sys.exit()
kinds = sorted({s["kind"] for s in r.get("stages", [])} - {"direct"}) or ["direct"]
print(f"  {label:<6} {'+'.join(kinds):<22} {r['newton_iterations']:>5} Newton iterations {r['seconds']:>8.2f} s  residual {r['residual_l2']:.1e}")
PY
}
S=data/surfaces
for c in "builtin:torus torus_far" "builtin:torus torus_small" "builtin:torus torus_big" "builtin:torus torus_cluster" \
         "$S/spot.obj spot45" "$S/maxplanck_9k.obj maxplanck90" "builtin:torus torus exp-y:15" "builtin:torus torus exp-y:20"; do
  set -- $c
  echo "$2 ${3:-uniform} on $1"
  density=()
  [ $# -ge 3 ] && density=(--density "$3")
  [ -n "$BASE" ] && run "$BASE" base --source "$1" --target "$OUT/$2.txt" "${density[@]}"
  run target/release/monge new --source "$1" --target "$OUT/$2.txt" "${density[@]}"
done
