#!/usr/bin/env bash
# perf/gpu.sh: the GPU benchmark in one call, for a machine with an NVIDIA GPU and nvcc but no
# network. Builds Kokkos 3.4.01 with CUDA (tools/bootstrap.sh --cuda: the same patches from
# tools/patches, from the Kokkos source carried along in third_party_src/kokkos-3.4.01), builds
# the `cuda` preset (only the CLI and the push benchmark), runs
#   build/cuda/bin/spoutflow_bench_push scenes/wurster.toml --max-n 10000000
#   build/cuda/bin/spoutflow run scenes/wurster.toml --particles 1000000     (the flagship)
# and writes both tables with `nvidia-smi -L` to perf/gpu-results-<date>.txt (also copied into
# $OUT when that folder exists). Everything is meant to finish within 10 minutes.
#
#   perf/gpu.sh                   build and run
#   perf/gpu.sh --build-only      build, run nothing (what a machine without a GPU can check)
#   Kokkos_ROOT=DIR perf/gpu.sh   use that Kokkos (it must have CUDA); none is built
#   SPOUTFLOW_CUDA_ARCH=NAME      Kokkos 3.4 arch (TURING75, AMPERE80, AMPERE86, ...) instead of the
#                                 one picked from `nvidia-smi --query-gpu=compute_cap`
#   SPOUTFLOW_CACHE=DIR           where the CUDA Kokkos goes (default build/gpu-cache, which stays
#                                 with the ignored build tree, so a rerun skips it)
#
# Needs: cmake, g++, nvcc (PATH or /usr/local/cuda/bin), the -dev packages tools/bootstrap.sh
# installs (toml++, CLI11; Catch2 only for the tests, not built here), and the Kokkos source:
# run `tools/bootstrap.sh --cuda` (or --vendor-src) on a machine with network first; the folder
# is git-ignored, so hand it over explicitly (for the device tool: carry third_party_src/kokkos-3.4.01).
#
# Kokkos 3.4 knows no GPU newer than sm_86: on compute capability 9.0 and later the code is sm_80
# plus compute_80 PTX, which the driver JIT-compiles at first launch (cached; the benchmark takes
# the median of 3 repetitions, so the first one absorbs it).
#
# Checked on a machine with nvcc 13.0 and no GPU: `SPOUTFLOW_CACHE=$(mktemp -d) perf/gpu.sh
# --build-only` in a copy of the repository (an empty cache, so the Kokkos source came from
# third_party_src/ and nothing was downloaded) built the CUDA Kokkos and both binaries; without
# --build-only it stops after the build with "no NVIDIA GPU visible" and exit code 3.
set -euo pipefail
cd "$(dirname "$0")/.."
REPO="$(pwd)"
T0=$SECONDS
BUDGET=570          # s: stop starting new runs past this, so the whole call stays under 10 min

say()  { printf '[gpu.sh %3ds] %s\n' "$((SECONDS - T0))" "$*" >&2; }
die()  { say "ERROR: $*"; exit 1; }
left() { local l=$((BUDGET - (SECONDS - T0))); [ "$l" -gt 0 ] && echo "$l" || echo 0; }

build_only=0
for a in "$@"; do
  case "$a" in
    --build-only) build_only=1 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    *) die "unknown argument: $a (try --help)" ;;
  esac
done

# --- tools ------------------------------------------------------------------------------------
NVCC="$(command -v nvcc 2>/dev/null || true)"
if [ -z "$NVCC" ] && [ -x /usr/local/cuda/bin/nvcc ]; then NVCC=/usr/local/cuda/bin/nvcc; fi
[ -n "$NVCC" ] || die "nvcc not found (neither on PATH nor /usr/local/cuda/bin): this script needs the CUDA toolkit"
export PATH="$(dirname "$NVCC"):$PATH"
command -v cmake >/dev/null || die "cmake not found"
command -v g++ >/dev/null || die "g++ not found (nvcc_wrapper's host compiler)"
command -v make >/dev/null || [ -n "${CMAKE_GENERATOR:-}" ] || die "make not found (or set CMAKE_GENERATOR=Ninja)"
for h in toml++/toml.h CLI/CLI.hpp; do
  [ -f "/usr/include/$h" ] || say "warning: /usr/include/$h not found; configure will fail unless it is elsewhere (Debian: libtomlplusplus-dev, libcli11-dev)"
done
nvcc_version="$("$NVCC" --version | sed -n 's/.*release \([0-9.]*\).*/\1/p')"
say "nvcc $nvcc_version at $NVCC"

# --- GPU and architecture ---------------------------------------------------------------------
gpu=0; cc=""
if command -v nvidia-smi >/dev/null 2>&1 && nvidia-smi -L >/dev/null 2>&1; then
  gpu=1
  cc="$(nvidia-smi --query-gpu=compute_cap --format=csv,noheader 2>/dev/null | head -n1 | tr -d ' ' || true)"
fi
arch_note=""
if [ -n "${SPOUTFLOW_CUDA_ARCH:-}" ]; then
  arch="$SPOUTFLOW_CUDA_ARCH"; arch_note="from SPOUTFLOW_CUDA_ARCH"
else
  case "$cc" in
    7.0) arch=VOLTA70 ;;  7.2) arch=VOLTA72 ;;  7.5) arch=TURING75 ;;  8.0) arch=AMPERE80 ;;
    8.6|8.7|8.9) arch=AMPERE86 ;;            # sm_86 code runs on 8.7 and 8.9
    "") arch=AMPERE80; arch_note="compute capability unknown: sm_80 + PTX" ;;
    [0-6].*) die "compute capability $cc: too old for this toolkit and Kokkos' CUDA backend" ;;
    *) arch=AMPERE80; arch_note="compute capability $cc is newer than Kokkos 3.4 knows: sm_80 + PTX (JIT)" ;;
  esac
  [ -n "$arch_note" ] || arch_note="compute capability $cc"
fi
say "Kokkos arch $arch ($arch_note)"
export CUDA_CACHE_MAXSIZE="${CUDA_CACHE_MAXSIZE:-4294967296}"   # keep the JIT'ed PTX between runs

# --- Kokkos with CUDA ---------------------------------------------------------------------------
if [ -n "${Kokkos_ROOT:-}" ]; then
  grep -Eq '^#define KOKKOS_ENABLE_CUDA([[:space:]]|$)' "$Kokkos_ROOT/include/KokkosCore_config.h" 2>/dev/null \
    || die "Kokkos_ROOT=$Kokkos_ROOT is not a Kokkos with CUDA"
  kokkos="$Kokkos_ROOT"; say "Kokkos_ROOT given: $kokkos"
else
  [ -f third_party_src/kokkos-3.4.01/CMakeLists.txt ] || [ -f "${SPOUTFLOW_CACHE:-$REPO/build/gpu-cache}/src/kokkos-3.4.01/CMakeLists.txt" ] \
    || die "no Kokkos source: third_party_src/kokkos-3.4.01 is missing. Run tools/bootstrap.sh --cuda (or --vendor-src) where there is network and bring that folder along (it is git-ignored)."
  say "building Kokkos 3.4.01 (CUDA, $arch) if not yet built ..."
  kokkos="$(SPOUTFLOW_SKIP_APT=1 SPOUTFLOW_CACHE="${SPOUTFLOW_CACHE:-$REPO/build/gpu-cache}" \
            SPOUTFLOW_CUDA_ARCH="$arch" tools/bootstrap.sh --cuda)" \
    || die "the CUDA Kokkos build failed (see above)"
  [ -n "$kokkos" ] || die "tools/bootstrap.sh --cuda built nothing"
fi
say "Kokkos: $kokkos"

# --- spoutflow, cuda preset ---------------------------------------------------------------------
tests=ON
[ -f /usr/include/catch2/catch.hpp ] || tests=OFF   # the tests are not built here; without Catch2 configure would fail
mkdir -p build
cmake --preset cuda -DKokkos_ROOT="$kokkos" -DSPOUTFLOW_BUILD_TESTS="$tests" > build/gpu-configure.log 2>&1 \
  || { tail -40 build/gpu-configure.log >&2; die "configure (cmake --preset cuda) failed; log: build/gpu-configure.log"; }
say "building spoutflow and spoutflow_bench_push (cuda preset, $(nproc) jobs) ..."
cmake --build --preset cuda -j "$(nproc)" --target spoutflow spoutflow_bench_push > build/gpu-build.log 2>&1 \
  || { grep -E 'error|Error' build/gpu-build.log | head -30 >&2; die "build failed; log: build/gpu-build.log"; }
say "built build/cuda/bin/spoutflow and build/cuda/bin/spoutflow_bench_push"

if [ "$build_only" = 1 ]; then say "--build-only: done"; exit 0; fi
if [ "$gpu" != 1 ]; then say "no NVIDIA GPU visible (nvidia-smi -L fails or is missing): built, nothing run"; exit 3; fi

# --- runs ---------------------------------------------------------------------------------------
stamp="$(date -u +%Y-%m-%d)"
res="perf/gpu-results-$stamp.txt"
[ -e "$res" ] && res="perf/gpu-results-$stamp-$(date -u +%H%M%S).txt"
commit="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
{
  echo "# spoutflow GPU results, $(date -u '+%Y-%m-%d %H:%M UTC'), commit $commit"
  echo "## nvidia-smi -L"
  nvidia-smi -L
  echo
  nvidia-smi --query-gpu=name,compute_cap,driver_version,memory.total,clocks.max.sm,clocks.max.memory --format=csv 2>/dev/null || true
  echo "nvcc $nvcc_version; Kokkos 3.4.01 arch $arch ($arch_note)"
  echo
} > "$res"

run_step() {  # run_step TITLE CMD...: stdout into the results, stderr into a log, within the budget
  local title="$1"; shift
  local err="build/gpu-${title// /-}.err"
  local l; l="$(left)"
  if [ "$l" -lt 30 ]; then say "skipping '$title': time budget spent"; echo "## $title: skipped (time budget)" >> "$res"; return 0; fi
  say "running: $* (at most ${l}s)"
  echo "## $title" >> "$res"
  echo "\$ $*" >> "$res"
  local t=$SECONDS rc=0
  timeout "$l" "$@" >> "$res" 2> "$err" || rc=$?
  echo "(exit $rc, $((SECONDS - t)) s wall)" >> "$res"; echo >> "$res"
  if [ "$rc" != 0 ]; then
    say "'$title' ended with exit code $rc; its stderr:"; tail -20 "$err" >&2
  fi
  return 0
}
run_step "push benchmark" build/cuda/bin/spoutflow_bench_push scenes/wurster.toml --max-n 10000000
run_step "flagship run" build/cuda/bin/spoutflow run scenes/wurster.toml --particles 1000000 --out build/gpu-flagship-out --quiet

say "results: $res"
if [ -n "${OUT:-}" ] && [ -d "$OUT" ]; then cp "$res" "$OUT/"; say "copied to \$OUT/$(basename "$res")"; fi
cat "$res"
