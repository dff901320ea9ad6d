#!/usr/bin/env bash
# Sets up bezcore on a fresh Debian/Ubuntu machine: the system packages it builds with (when
# missing), a virtual environment in .venv, and the package with its OpenCL (PyOpenCL + PoCL),
# plotting and test extras. Safe to run again: it only installs what is missing and rebuilds.
set -euo pipefail
cd "$(dirname "$0")/.."

# (installed, not just known to dpkg: a removed package keeps a "config-files" status)
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q ' installed$'; }
missing=()
for pkg in libglm-dev g++ python3-venv; do
  installed "$pkg" || missing+=("$pkg")
done
if ((${#missing[@]})); then
  # python3-venv is only needed where the interpreter lacks venv (Debian's python3)
  if python3 -c "import venv, ensurepip" 2>/dev/null; then
    missing=("${missing[@]/python3-venv/}")
  fi
fi
missing=($(printf '%s\n' "${missing[@]}" | grep -v '^$' || true))
if ((${#missing[@]})); then
  echo "setup: installing system packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install -q --disable-pip-version-check ".[opencl,plot,test]"

# PyPI's PoCL (3.0, LLVM 14) compiles no kernel on a CPU its LLVM does not know (AMD Zen 5:
# "unknown target CPU 'generic'"). Where no OpenCL device compiles one, the distribution's PoCL
# (pocl-opencl-icd) goes beside it, and bezcore takes the first device that compiles. Best
# effort: without apt-get or the rights to use it, setup goes on (the CPU backend needs none).
probe='import pyopencl as cl; from bezcore.backends.opencl import _default_device; print(_default_device(cl).name)'
if ! .venv/bin/python -c "$probe" >/dev/null 2>&1 && command -v apt-get >/dev/null && ! installed pocl-opencl-icd; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then SUDO="sudo"; else SUDO="none"; fi
  fi
  why=$(.venv/bin/python -c "$probe" 2>&1 | tail -1 || true)
  if [ "$SUDO" = "none" ]; then
    echo "setup: no OpenCL device compiles a kernel ($why); install pocl-opencl-icd as root for the OpenCL backend"
  else
    echo "setup: no OpenCL device compiles a kernel ($why); installing the distribution's PoCL (pocl-opencl-icd)"
    { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
        pocl-opencl-icd >/dev/null; } || echo "setup: could not install pocl-opencl-icd; the OpenCL backend may not work"
  fi
fi
echo "setup: OpenCL device: $(.venv/bin/python -c "$probe" 2>&1 | tail -1)"
echo "setup: bezcore installed in .venv ($(.venv/bin/python -c 'import bezcore; print(bezcore.__version__)'))"
