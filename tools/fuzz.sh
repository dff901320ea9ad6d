#!/usr/bin/env bash
# Coverage-guided fuzzing of bezcore's scene parsers and adaptive tessellator with libFuzzer +
# ASan + UBSan.
#
#   bash tools/fuzz.sh [SECONDS]        (default 60; run from anywhere, works on the repo it sits in)
#
# Installs clang-14 and its libFuzzer runtime when missing (Debian: clang-14, libclang-rt-14-dev),
# builds build/fuzz/fuzz_bv_parser, build/fuzz/fuzz_mesh_parsers and build/fuzz/fuzz_tessellate
# with the whole core instrumented, seeds the corpora (../shared/data/*.bv plus small
# .bv/.obj/.off seeds written here; random bytes for the tessellator), runs the three fuzzers
# side by side for SECONDS each and prints one summary line. Exits non-zero when a fuzzer
# found a crash, sanitizer report, leak, timeout or out-of-memory (reproducer under
# build/fuzz/artifacts/), or when the build fails. See docs/FUZZING.md.
#
# Environment overrides: BEZCORE_FUZZ_BUILD (build dir, default build/fuzz),
# BEZCORE_FUZZ_DATA (.bv seed dir, default ../shared/data), BEZCORE_FUZZ_MAX_LEN (default 65536),
# BEZCORE_FUZZ_RSS_MB (default 2048), BEZCORE_FUZZ_TIMEOUT (per input, default 10 s).
set -euo pipefail

DURATION=${1:-60}
if ! [[ "$DURATION" =~ ^[0-9]+$ ]] || [ "$DURATION" -lt 1 ]; then
  echo "usage: $0 [SECONDS]   (a positive whole number of seconds)" >&2
  exit 2
fi

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
BUILD=${BEZCORE_FUZZ_BUILD:-build/fuzz}
DATA=${BEZCORE_FUZZ_DATA:-../shared/data}
MAX_LEN=${BEZCORE_FUZZ_MAX_LEN:-65536}
RSS_MB=${BEZCORE_FUZZ_RSS_MB:-2048}
TIMEOUT=${BEZCORE_FUZZ_TIMEOUT:-10}
CXX_BIN=clang++-14
LLVM_BIN=/usr/lib/llvm-14/bin

log() { echo "fuzz.sh: $*" >&2; }

# --- toolchain -------------------------------------------------------------------------------
fuzzer_runtime() {
  local dir
  dir=$("$CXX_BIN" -print-resource-dir 2>/dev/null) || return 1
  [ -e "$dir/lib/linux/libclang_rt.fuzzer-$(uname -m).a" ]
}

ensure_toolchain() {
  local need=()
  command -v "$CXX_BIN" >/dev/null 2>&1 || need+=(clang-14)
  if ! command -v "$CXX_BIN" >/dev/null 2>&1 || ! fuzzer_runtime; then need+=(libclang-rt-14-dev); fi
  [ -x "$LLVM_BIN/llvm-symbolizer" ] || need+=(llvm-14)          # readable sanitizer stacks
  command -v cmake >/dev/null 2>&1 || need+=(cmake)
  command -v ninja >/dev/null 2>&1 || command -v make >/dev/null 2>&1 || need+=(make)
  [ -e /usr/include/glm/glm.hpp ] || need+=(libglm-dev)
  [ ${#need[@]} -eq 0 ] && return 0

  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 || { log "need root (or sudo) to install: ${need[*]}"; exit 1; }
    sudo=(sudo)
  fi
  command -v apt-get >/dev/null 2>&1 || { log "no apt-get; install by hand: ${need[*]}"; exit 1; }
  log "installing ${need[*]}"
  export DEBIAN_FRONTEND=noninteractive
  if ! "${sudo[@]}" apt-get install -y --no-install-recommends "${need[@]}" >/dev/null; then
    "${sudo[@]}" apt-get update >/dev/null
    "${sudo[@]}" apt-get install -y --no-install-recommends "${need[@]}" >/dev/null
  fi
  fuzzer_runtime || { log "clang-14 has no libFuzzer runtime (libclang-rt-14-dev)"; exit 1; }
}

# --- build -----------------------------------------------------------------------------------
# The core library is compiled with coverage (fuzzer-no-link) and the sanitizers too; without that
# libFuzzer would see no coverage inside the parsers and ASan would miss their bad accesses.
SAN_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g"

build() {
  local gen=()
  if [ ! -f "$BUILD/CMakeCache.txt" ]; then
    if command -v ninja >/dev/null 2>&1; then gen=(-G Ninja); else gen=(-G "Unix Makefiles"); fi
  fi
  cmake -S . -B "$BUILD" "${gen[@]}" \
    -DCMAKE_CXX_COMPILER="$CXX_BIN" \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS="$SAN_FLAGS" \
    -DBEZCORE_BUILD_FUZZERS=ON -DBEZCORE_BUILD_PYTHON=OFF -DBEZCORE_BUILD_TESTS=OFF \
    -DCMAKE_DISABLE_FIND_PACKAGE_OpenMP=ON >"$BUILD/configure.log" 2>&1 ||
    { cat "$BUILD/configure.log" >&2; log "cmake configure failed"; exit 1; }
  cmake --build "$BUILD" --target fuzz_bv_parser fuzz_mesh_parsers fuzz_tessellate -j "$(nproc)" >"$BUILD/build.log" 2>&1 ||
    { tail -n 60 "$BUILD/build.log" >&2; log "build failed"; exit 1; }
}

# --- seeds and dictionaries ------------------------------------------------------------------
write_seeds() {
  local s="$BUILD/seeds"
  rm -rf "$s"
  mkdir -p "$s/bv" "$s/mesh" "$s/tess" "$BUILD/corpus/bv" "$BUILD/corpus/mesh" "$BUILD/corpus/tess" "$BUILD/artifacts"
  # The tessellator reads its batch, view and options from the bytes (fuzz_tessellate.cpp), so
  # any bytes make a case: a few fixed pseudo-random ones to start from.
  local k
  for k in 1 2 3 4 5 6 7 8; do
    LC_ALL=C awk -v seed="$k" 'BEGIN { srand(seed); for (i = 0; i < 96 * seed; i++) printf "%c", int(rand() * 256) }' \
      >"$s/tess/random_$k"
  done
  local n=0 f
  for f in "$DATA"/*.bv; do
    [ -e "$f" ] || continue
    cp "$f" "$s/bv/"
    n=$((n + 1))
  done
  [ "$n" -gt 0 ] || log "warning: no .bv files in $DATA; using only the built-in seeds"

  # Kinds the shared scenes may not cover: groups with a subdivision hint, PN triangle (9),
  # PN quad (10), rational (8), general tensor (5), polyhedron (1).
  printf 'group 2 lid #3\n9 1 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 1\n0 0 1\n' >"$s/bv/pn_tri.bv"
  printf 'Group 1 quad\n10 1 1 1 1\n0 0 0 0 1 0\n1 0 0 1 1 0\n0 0 1 0 0 1 0 0 1 0 0 1\n' >"$s/bv/pn_quad.bv"
  printf '8 1 2\n0 0 0 1  0 1 0 1  0 2 0 2\n1 0 0 1  1 1 1 1  1 2 0 1\n' >"$s/bv/rational.bv"
  printf 'group 0 a\n5 2 1\n0 0 0 1 0 0\n0 1 0 1 1 0\n0 2 0 1 2 0\ngroup 3 b #0\n4 1\n0 0 0 1 0 0 0 1 0 1 1 1e-3\n' >"$s/bv/groups.bv"
  printf '1 4 2\n0 0 0 1 0 0 0 1 0 0 0 1\n3 0 1 2\n3 0 2 3\n3 1\n1.5 +2 -7.25e+1\n0 1 0\n1 0 0\n' >"$s/bv/poly_tri.bv"

  printf '# cube\nmtllib x.mtl\no cube\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1 1.0\nvt 0 0\nvn 0 0 1\ng bottom\nusemtl m\nf 1 2 3 4\ng top\ns off\nf 5/1 6/1 7/1 8/1\nf 1//1 2//1 6//1 5//1\n' >"$s/mesh/cube.obj"
  printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf -4 -3 -2\nf 1/1/1 2/2/2 4/4/4\no\nf 2 3 4\nl 1 2\n' >"$s/mesh/tetra.obj"
  printf 'OFF\n# tetrahedron\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3 255 0 0\n3 1 2 3\n3 0 2 3 0.5 0.5 0.5 1\n' >"$s/mesh/tetra.off"
  printf 'OFF 5 1 0\n0 0 0  1 0 0  1 1 0  0 1 0  0.5 0.5 1e-2\n5 0 1 2 3 4\n' >"$s/mesh/pentagon.off"
  printf 'OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n' >"$s/mesh/nofaces.off"
  # Regression seeds for the two budget bugs found by this harness (docs/FUZZING.md): OBJ groups
  # each copying every vertex, and an OFF face larger than the 3-index allowance per face.
  { printf 'v 0 0 0\n%.0s' $(seq 300); printf 'g\nf 1 2 3\n%.0s' $(seq 10); } >"$s/mesh/regress_obj_copies.obj"
  { printf 'OFF 1 1 0\n0 0 0\n1100 '; printf '0 %.0s' $(seq 1100); printf '\n'; } >"$s/mesh/regress_off_bigface.off"
  # The tessellator's: a net whose zero weights outlast the raisings of its degree, bounded with
  # the raised degrees on the file's smaller net (a heap overflow; kept as found).
  cp cpp/fuzz/regress/tess_*.bin "$s/tess/"

  printf '%s\n' '"group"' '"Group"' '" #"' '"#"' '"\x0a"' '" "' '"-"' '"+"' '"."' '"e-"' '"E+"' \
    '"inf"' '"nan"' '"1e308"' '"1e309"' '"1"' '"3"' '"4"' '"5"' '"8"' '"9"' '"10"' '"64"' '"65"' \
    '"2147483647"' '"2147483648"' '"9223372036854775807"' >"$BUILD/bv.dict"
  printf '%s\n' '"OFF"' '"v "' '"f "' '"g "' '"o "' '"vt "' '"vn "' '"# "' '"/"' '"//"' '"\x0a"' \
    '" "' '"-"' '"+"' '"."' '"e-"' '"1"' '"-1"' '"0"' '"2147483647"' '"2147483648"' \
    '"999999999999"' '"1e309"' '"nan"' >"$BUILD/mesh.dict"
}

# --- run -------------------------------------------------------------------------------------
run_fuzzer() {  # name corpus-kind (bv | mesh | tess)
  local name=$1 extra=()
  # text formats get a dictionary; the tessellator's bytes are numbers, and a few KiB say all
  if [ -f "$BUILD/$2.dict" ]; then extra+=(-dict="$BUILD/$2.dict" -max_len="$MAX_LEN"); else extra+=(-max_len=4096); fi
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:allocator_may_return_null=0:${ASAN_OPTIONS:-}" \
  UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:${UBSAN_OPTIONS:-}" \
  ASAN_SYMBOLIZER_PATH="$LLVM_BIN/llvm-symbolizer" \
    "$BUILD/fuzz_$name" -max_total_time="$DURATION" -timeout="$TIMEOUT" \
      -rss_limit_mb="$RSS_MB" -print_final_stats=1 "${extra[@]}" \
      -artifact_prefix="$BUILD/artifacts/$name-" \
      "$BUILD/corpus/$2" "$BUILD/seeds/$2" >"$BUILD/$name.log" 2>&1
}

stat_of() { sed -n "s/^stat::$2: *//p" "$1" | tail -n 1; }

summarize() {  # name rc -> prints "name: N execs @ R/s cov C ft F corpus K: RESULT"
  local name=$1 rc=$2 f="$BUILD/$1.log" execs rate cov ft corp result
  execs=$(stat_of "$f" number_of_executed_units)
  rate=$(stat_of "$f" average_exec_per_sec)
  cov=$(grep -oE 'cov: [0-9]+' "$f" | tail -n 1 | cut -d' ' -f2 || true)
  ft=$(grep -oE 'ft: [0-9]+' "$f" | tail -n 1 | cut -d' ' -f2 || true)
  corp=$(grep -oE 'corp: [0-9]+' "$f" | tail -n 1 | cut -d' ' -f2 || true)
  if [ "$rc" -eq 0 ]; then
    result=ok
  elif grep -q 'ERROR: LeakSanitizer' "$f"; then result=LEAK
  elif grep -q 'ALARM: working on the last Unit' "$f"; then result=TIMEOUT
  elif grep -q 'out-of-memory' "$f"; then result=OOM
  elif grep -q 'bezcore fuzz:' "$f"; then result="CONTRACT-BUG"
  else result="CRASH(rc=$rc)"
  fi
  local art
  art=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$f" | tail -n 1)
  if [ -n "$art" ]; then result="$result reproducer=$art"; fi
  echo "$name: ${execs:-0} execs @ ${rate:-0}/s cov ${cov:-0} ft ${ft:-0} corpus ${corp:-0}: $result"
}

mkdir -p "$BUILD"
ensure_toolchain
build
write_seeds

log "fuzzing parse_bv, parse_obj+parse_off and tessellate_adaptive for $DURATION s each (logs in $BUILD/*.log)"
names=(bv_parser mesh_parsers tessellate)
kinds=(bv mesh tess)
pids=() rcs=() sums=()
for i in 0 1 2; do
  run_fuzzer "${names[$i]}" "${kinds[$i]}" &
  pids+=($!)
done
for i in 0 1 2; do
  rc=0
  wait "${pids[$i]}" || rc=$?
  rcs+=("$rc")
done
total=0 verdict=PASS
for i in 0 1 2; do
  sums+=("$(summarize "${names[$i]}" "${rcs[$i]}")")
  if [ "${rcs[$i]}" -ne 0 ]; then
    verdict=FAIL
    echo "----- tail of $BUILD/${names[$i]}.log -----" >&2
    tail -n 40 "$BUILD/${names[$i]}.log" >&2
  fi
  total=$((total + $(echo "${sums[$i]}" | sed -E 's/^[^:]+: ([0-9]+) .*/\1/')))
done
echo "fuzz summary ($DURATION s): $total executions; ${sums[0]}; ${sums[1]}; ${sums[2]}; $verdict"
[ "$verdict" = PASS ]
