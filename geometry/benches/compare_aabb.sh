#!/usr/bin/env bash
# monge's BVH closest-point queries against CGAL's AABB tree (Epick, accelerated distance queries) on the same
# ~100k-triangle surface and the same 200k queries (in the bounding box, and near the surface), measured in one
# run each. Figures only: nothing here judges a time. Needs g++ and Debian's libcgal-dev (header-only).
#
#   geometry/benches/compare_aabb.sh [DIR]      (default DIR: $CARGO_TARGET_DIR/aabb-compare)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target-bench}"
dir="${1:-$CARGO_TARGET_DIR/aabb-compare}"
mkdir -p "$dir"
bin="$dir/aabb"
src="$root/geometry/benches/cgal/aabb.cpp"
if [ ! -x "$bin" ] || [ "$src" -nt "$bin" ]; then
  printf '#include <CGAL/AABB_tree.h>\n' | g++ -std=c++17 -fsyntax-only -x c++ - 2>/dev/null \
    || { echo "compare_aabb.sh: g++ or libcgal-dev missing (apt-get install -y g++ libcgal-dev libgmp-dev)" >&2; exit 1; }
  g++ -O3 -DNDEBUG -std=c++17 "$src" -o "$bin" -lgmp -lmpfr
fi
cargo run --release -q -p monge-geometry --example bvh_throughput -- --dump "$dir" | tee "$dir/monge.txt"
for q in box near; do
  echo "CGAL AABB tree, queries_$q: $("$bin" "$dir/torus.off" "$dir/queries_$q.txt")"
done
