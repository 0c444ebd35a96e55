#!/usr/bin/env bash
# Install coathanger and everything it needs on a Debian 12 machine:
#   1. Debian packages: compilers, LAPACK/BLAS, pkg-config, Python headers/pip/venv,
#      and AUTO-07p (some tests compare against it side by side);
#   2. the package itself with its test extra: python3 -m pip install ".[test]"
#      (a regular install, not editable: the compiled engine is built here);
#   3. the virtual environment for AUTO-07p's Python layer (numpy<1.24),
#      /opt/coathanger-auto07p-venv (tools/setup_auto07p_venv.sh).
# Idempotent: Debian packages already present are not fetched again.
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""
if [ "$(id -u)" != 0 ]; then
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

# Debian's own python3 is "externally managed" (PEP 668); installing into it
# needs this flag. It is ignored by a pip that does not know it.
export PIP_BREAK_SYSTEM_PACKAGES=1
echo "install.sh: python3 -m pip install \".[test]\" ($(command -v python3))"
python3 -m pip install ".[test]"
# pyenv only creates the `coathanger` shim on a rehash.
if command -v pyenv >/dev/null 2>&1; then
    pyenv rehash || true
fi

# AUTO-07p 0.9.2's Python layer needs numpy<1.24, which has wheels only up to
# Python 3.11: prefer Debian 12's own python3 (3.11) for that venv.
auto_py="python3"
if [ -x /usr/bin/python3 ]; then
    auto_py="/usr/bin/python3"
fi
$SUDO env PYTHON="$auto_py" bash tools/setup_auto07p_venv.sh

echo "install.sh: done"
