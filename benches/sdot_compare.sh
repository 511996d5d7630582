#!/usr/bin/env bash
# Semi-discrete OT: monge against sdot (PyPI), side by side in one run (issue 6). Installs the baseline in
# benches/venv (Python 3.12 from pyenv, sdot==2026.10.22.1 and jax) when missing, builds monge in release,
# then runs benches/sdot_compare.py. Arguments are passed on (e.g. --sizes 100000 --repeats 3).
# `--volume-mesh [ARGS]` runs benches/sdot_volume_mesh.py instead (issue 5: both solvers on the same 105k-tet mesh).
set -euo pipefail
cd "$(dirname "$0")/.."
PY312=${PY312:-$(ls -d /root/.pyenv/versions/3.12*/bin/python3.12 2>/dev/null | head -1 || true)}
if [ ! -x benches/venv/bin/python ]; then
  "${PY312:-python3.12}" -m venv benches/venv
fi
benches/venv/bin/python -c "import sdot, jax, numpy" 2>/dev/null || \
  benches/venv/bin/pip install -q sdot==2026.10.22.1 jax numpy || echo "sdot could not be installed; monge alone"
cargo build --release --bin monge
if [ "${1:-}" = "--volume-mesh" ]; then
  shift
  exec benches/venv/bin/python benches/sdot_volume_mesh.py "$@"
fi
exec benches/venv/bin/python benches/sdot_compare.py "$@"
