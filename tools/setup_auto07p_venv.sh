#!/usr/bin/env bash
# Create (idempotently) the virtual environment in which Debian's AUTO-07p
# 0.9.2 Python layer runs correctly: it needs numpy < 1.24 (with numpy 2 or
# Debian's 1.24 a restart from a solution fails inside its parseS.py).
#   COATHANGER_AUTO07P_VENV: where (default .venv-auto07p in the clone, where
#                            the tests look: tests/auto07p.py)
#   PYTHON: the interpreter it is made from (default Debian's /usr/bin/python3,
#           3.11: numpy 1.23 has wheels only up to Python 3.11)
# Skips all work when the venv exists and its numpy imports and is < 1.24.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
VENV="${COATHANGER_AUTO07P_VENV:-$repo/.venv-auto07p}"
if [ -z "${PYTHON:-}" ]; then
    PYTHON=python3
    [ -x /usr/bin/python3 ] && PYTHON=/usr/bin/python3
fi

check() {
    [ -x "$VENV/bin/python" ] && "$VENV/bin/python" - <<'PYEOF' >/dev/null 2>&1
import numpy, sys
major, minor = (int(x) for x in numpy.__version__.split('.')[:2])
sys.exit(0 if (major, minor) < (1, 24) else 1)
PYEOF
}

if check; then
    echo "setup_auto07p_venv: $VENV is present and working"
    exit 0
fi
echo "setup_auto07p_venv: creating $VENV ($PYTHON)"
"$PYTHON" -m venv --clear "$VENV"
"$VENV/bin/python" -m pip install --quiet "numpy<1.24"
if check; then
    echo "setup_auto07p_venv: done ($("$VENV/bin/python" -c 'import numpy; print("numpy", numpy.__version__)'))"
else
    echo "setup_auto07p_venv: numpy<1.24 not importable in $VENV" >&2
    exit 1
fi
