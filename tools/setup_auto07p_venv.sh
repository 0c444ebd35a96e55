#!/usr/bin/env bash
# Create (idempotently) the virtual environment in which Debian's AUTO-07p
# 0.9.2 Python layer runs correctly: it needs numpy < 1.24.
#   VENV=/opt/coathanger-auto07p-venv (override with COATHANGER_AUTO07P_VENV)
# Skips all work when the venv exists and its numpy imports and is < 1.24.
set -euo pipefail
VENV="${COATHANGER_AUTO07P_VENV:-/opt/coathanger-auto07p-venv}"
PY="${PYTHON:-python3}"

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
echo "setup_auto07p_venv: creating $VENV"
"$PY" -m venv --clear "$VENV"
"$VENV/bin/python" -m pip install --quiet "numpy<1.24"
if check; then
    echo "setup_auto07p_venv: done ($("$VENV/bin/python" -c 'import numpy; print("numpy", numpy.__version__)'))"
else
    echo "setup_auto07p_venv: numpy<1.24 not importable in $VENV" >&2
    exit 1
fi
