#!/usr/bin/env bash
# monge's exact predicates against robust, geometry-predicates and CGAL (Epick) on the same inputs.
#
#   benches/compare_predicates.sh [--n N] [--reps R] [--dir DIR] [--only orient3d,insphere,...]
#
# Builds CGAL's side (benches/cgal/build.sh, which installs libcgal-dev if missing) and the Rust
# side (bench target predicates_compare), then runs the Rust side, which writes the input files
# (little-endian f64 tuples), runs CGAL's program on each and prints the table: median ns per call,
# ratios, sign disagreements. Figures only: nothing here judges a time.
# CARGO_TARGET_DIR is honoured (default: target-bench, to stay off the lock of other builds).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target-bench}"

cgal_bin="$(benches/cgal/build.sh)"

# The executable path comes from cargo's JSON messages, so that it is the one just built.
rust_bin="$(cargo bench --bench predicates_compare --no-run --message-format=json-render-diagnostics \
  | python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "predicates_compare" and m.get("executable"):
        print(m["executable"])
')"
if [ -z "$rust_bin" ]; then
  echo "compare_predicates.sh: no predicates_compare executable from cargo" >&2
  exit 1
fi

dir="${CARGO_TARGET_DIR}/predicates-compare"
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --dir) dir="$2"; shift 2 ;;
    --n|--reps|--only) args+=("$1" "$2"); shift 2 ;;
    *) echo "compare_predicates.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done

"$rust_bin" --dir "$dir" --cgal "$cgal_bin" ${args[@]+"${args[@]}"}
