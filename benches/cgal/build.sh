#!/usr/bin/env bash
# Builds the CGAL side of benches/compare_predicates.sh against Debian's libcgal-dev (header-only).
# Installs the packages (and g++) when missing. Output: benches/cgal/build/predicates_bench
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

pkgs="libcgal-dev libgmp-dev libmpfr-dev g++"
installed="$(dpkg-query -W -f='${Status}\n' $pkgs 2>/dev/null | grep -c 'install ok installed' || true)"
if [ "$installed" -ne 4 ]; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update >&2
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y $pkgs >&2
fi

mkdir -p "$here/build"
src="$here/predicates_bench.cpp"
bin="$here/build/predicates_bench"
if [ ! -x "$bin" ] || [ "$src" -nt "$bin" ]; then
  g++ -O3 -DNDEBUG -std=c++17 "$src" -o "$bin" -lgmp -lmpfr >&2
fi
echo "$bin"
