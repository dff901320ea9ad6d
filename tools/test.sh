#!/usr/bin/env bash
# The whole test suite: set-up, the C++ unit tests (ctest), pytest (with the OpenCL backend on
# PoCL), and a bounded fuzzing run of the parsers and the tessellator. CI runs exactly this (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/setup.sh

echo "== ctest"
cmake -S . -B build/ctest -DBEZCORE_BUILD_PYTHON=OFF -DBEZCORE_BUILD_TESTS=ON -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/ctest -j "$(nproc)"
ctest --test-dir build/ctest --output-on-failure

echo "== OpenCL"
# CI has PoCL from the opencl extra: the OpenCL tests must run there, not skip.
if [ "${CI:-}" = "true" ] || [ "${BEZCORE_REQUIRE_OPENCL:-0}" = "1" ]; then
  .venv/bin/python -c "import bezcore, pyopencl as cl; from bezcore.backends.opencl import _default_device; print('OpenCL devices:', [x.name for x in bezcore.opencl_devices()], '- compiling on:', _default_device(cl).name)"
fi

echo "== pytest"
.venv/bin/python -m pytest -q tests

echo "== fuzz"
bash tools/fuzz.sh "${BEZCORE_FUZZ_SECONDS:-60}"
