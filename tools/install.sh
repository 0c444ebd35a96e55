#!/usr/bin/env bash
# Install coathanger and everything it needs on a Debian 12 machine, from a clone:
#   1. Debian packages (apt-get, with sudo unless root): compilers, LAPACK/BLAS,
#      pkg-config, Python headers/venv, and AUTO-07p (the side-by-side tests
#      and benchmarks run it; without it they skip);
#   2. the virtual environment .venv in the clone (PEP 668: Debian's python3
#      is externally managed) with the package and its extras, a regular
#      install (the compiled engine is built here): .venv/bin/coathanger;
#   3. AUTO-07p's own venv (its Python layer needs numpy<1.24):
#      .venv-auto07p, or COATHANGER_AUTO07P_VENV (tools/setup_auto07p_venv.sh).
# Idempotent: Debian packages and venvs already present are kept; the package
# is rebuilt and reinstalled from the clone.
#   PYTHON: the interpreter .venv is made from (default Debian's /usr/bin/python3)
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""
if [ "$(id -u)" != 0 ]; then
    if ! command -v sudo >/dev/null 2>&1; then
        echo "install.sh: not root and no sudo: cannot install the Debian packages" >&2
        exit 1
    fi
    SUDO="sudo"
fi

# libopenblas0-serial: Debian alternatives then serve liblapack.so.3/libblas.so.3 from
# OpenBLAS (about twice as fast as the reference BLAS here); the serial build,
# since the engine's dense panels are small and threads only add overhead.
DEB_PACKAGES="gfortran liblapack-dev libblas-dev libopenblas0-serial pkg-config auto-07p \
python3 python3-dev python3-pip python3-venv ca-certificates"

missing=""
for p in $DEB_PACKAGES; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $p"
    fi
done
if [ -n "$missing" ]; then
    echo "install.sh: installing Debian packages:$missing"
    $SUDO apt-get update
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y $missing
else
    echo "install.sh: Debian packages already installed"
fi

if [ -z "${PYTHON:-}" ]; then
    PYTHON=python3
    [ -x /usr/bin/python3 ] && PYTHON=/usr/bin/python3
fi
VENV=.venv
if [ ! -x "$VENV/bin/python" ]; then
    echo "install.sh: creating the virtual environment $VENV ($PYTHON)"
    "$PYTHON" -m venv "$VENV"
fi
# every extra pyproject.toml declares (test, dask, ...): one list, no copy here, so CI
# (which runs this script) has Dask for the chart test on a local cluster
extras="$("$VENV/bin/python" - <<'PYEOF'
import sys
try:
    import tomllib
except ModuleNotFoundError:
    sys.exit("install.sh: Python >= 3.11 needed (tomllib); set PYTHON")
with open("pyproject.toml", "rb") as fh:
    print(",".join(tomllib.load(fh)["project"].get("optional-dependencies", {})))
PYEOF
)"
spec="."
[ -n "$extras" ] && spec=".[$extras]"
echo "install.sh: $VENV/bin/python -m pip install \"$spec\""
"$VENV/bin/python" -m pip install "$spec"

echo "install.sh: package installed (${SECONDS} s so far)"

bash tools/setup_auto07p_venv.sh

echo "install.sh: done in ${SECONDS} s: $VENV/bin/coathanger (or: source $VENV/bin/activate)"
