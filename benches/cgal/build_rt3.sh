#!/usr/bin/env bash
# Builds benches/cgal/build/rt3 (CGAL's Regular_triangulation_3, the peer of `monge triangulate`) against
# Debian's libcgal-dev, which is header-only. Idempotent: installs the packages only when the headers are
# missing and recompiles only when rt3.cpp is newer than the binary. Prints the binary's path on stdout.
#
#   benches/cgal/build_rt3.sh [--no-install]
#
# --no-install (used by tests/triangulation_cgal.rs): exit 3 with a message instead of running apt-get.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
pkgs="libcgal-dev libgmp-dev libmpfr-dev"
# A Rust-only machine has cc but not necessarily the C++ compiler.
if ! command -v g++ >/dev/null 2>&1; then pkgs="g++ $pkgs"; fi

install=1
case "${1:-}" in
  --no-install) install=0 ;;
  "") ;;
  *) echo "build_rt3.sh: unknown argument $1" >&2; exit 2 ;;
esac

# The compiler is asked, rather than dpkg, so that a CGAL installed some other way counts too.
headers_ok() {
  printf '#include <CGAL/Regular_triangulation_3.h>\n#include <gmp.h>\n#include <mpfr.h>\n' \
    | g++ -std=c++17 -fsyntax-only -x c++ - >/dev/null 2>&1
}

if ! headers_ok; then
  if [ "$install" -eq 0 ]; then
    echo "build_rt3.sh: g++ or the CGAL/GMP/MPFR headers missing; run benches/cgal/build_rt3.sh once (it runs" \
         "apt-get install -y $pkgs) or install those packages yourself" >&2
    exit 3
  fi
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update >&2
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y $pkgs >&2
  headers_ok || { echo "build_rt3.sh: headers still missing after apt-get install $pkgs" >&2; exit 1; }
fi

mkdir -p "$here/build"
src="$here/rt3.cpp"
bin="$here/build/rt3"
if [ ! -x "$bin" ] || [ "$src" -nt "$bin" ] || [ "$0" -nt "$bin" ]; then
  # Compile to a private name, then rename: a test binary and the bench script may build at the same time.
  tmp="$(mktemp "$here/build/rt3.XXXXXX")"
  trap 'rm -f "$tmp"' EXIT
  g++ -O3 -DNDEBUG -std=c++17 "$src" -o "$tmp" -lgmp -lmpfr >&2
  chmod +x "$tmp"
  mv -f "$tmp" "$bin"
fi
echo "$bin"
