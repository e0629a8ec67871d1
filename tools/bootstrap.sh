#!/usr/bin/env bash
# spoutflow bootstrap: installs the Debian packages the build needs and builds Kokkos 3.4.01
# (OpenMP + Serial) from Debian's `trilinos` source package into a cache prefix.
# Idempotent: a second run only checks and returns in seconds.
#
#   tools/bootstrap.sh            packages + Kokkos (OpenMP)   -> prints the Kokkos prefix
#   tools/bootstrap.sh --cuda     packages + Kokkos (CUDA + Serial), opt-in -> prints its prefix
#                                 ($CACHE/kokkos-3.4.01-cuda); needs nvcc (PATH or
#                                 /usr/local/cuda/bin), none needs a GPU. Without nvcc: a
#                                 message on stderr, nothing on stdout, exit 0. Also copies the
#                                 Kokkos source into third_party_src/kokkos-3.4.01 (ignored) for
#                                 perf/gpu.sh on a GPU machine without network.
#   tools/bootstrap.sh --vendor-src   only that copy (fetching the source if needed) -> its path
#   SPOUTFLOW_CUDA_ARCH=NAME      Kokkos 3.4 GPU arch for --cuda (default AMPERE80: sm_80 code
#                                 + compute_80 PTX, which newer GPUs JIT-compile)
#   SPOUTFLOW_CACHE=DIR           where Kokkos is built/installed (default ~/.cache/spoutflow)
#   SPOUTFLOW_SKIP_APT=1          do not call apt-get (packages already present)
#   Kokkos_ROOT=DIR               use your own Kokkos (3.4, 4.x or 5.x); nothing is built
#                                 (with --cuda only if that Kokkos has CUDA)
#
# The CUDA build applies tools/patches/kokkos-3.4.01-*.patch (Kokkos 3.4.01 predates CUDA 13:
# the new cudaMemPrefetchAsync signature and a half_t header that no longer compiles; each patch
# says what it changes) to a copy of the source and installs the patched bin/nvcc_wrapper,
# whose default architecture is set to the chosen one, as the compiler Kokkos records.
#
# Never writes a host name anywhere: the deb-src entries are derived from this machine's own
# apt configuration in a temporary folder.
set -euo pipefail

CACHE="${SPOUTFLOW_CACHE:-${HOME:-/root}/.cache/spoutflow}"
KOKKOS_PREFIX="$CACHE/kokkos-3.4.01-openmp"
CUDA_PREFIX="$CACHE/kokkos-3.4.01-cuda"
CUDA_ARCH="${SPOUTFLOW_CUDA_ARCH:-AMPERE80}"
SRC_CACHE="$CACHE/src"
JOBS="$(nproc 2>/dev/null || echo 2)"
REPO_ROOT="$(cd "$(dirname "$0")/.." && pwd)"
PATCH_DIR="$REPO_ROOT/tools/patches"
VENDOR_DIR="$REPO_ROOT/third_party_src/kokkos-3.4.01"

say()  { printf '[bootstrap] %s\n' "$*" >&2; }
warn() { printf '\n[bootstrap] WARNING: %s\n\n' "$*" >&2; }

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

PKGS=(build-essential cmake pkg-config git xz-utils dpkg-dev
      libeigen3-dev libhdf5-dev hdf5-tools libopenmpi-dev openmpi-bin catch2 libtomlplusplus-dev libcli11-dev
      libbenchmark-dev python3 python3-numpy python3-matplotlib python3-h5py)

install_packages() {
  [ "${SPOUTFLOW_SKIP_APT:-0}" = 1 ] && { say "SPOUTFLOW_SKIP_APT=1: not touching apt"; return; }
  local missing=()
  for p in "${PKGS[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ "${#missing[@]}" -eq 0 ]; then say "Debian packages: all present"; return; fi
  say "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" > /tmp/spoutflow-apt.log 2>&1 \
    || { tail -30 /tmp/spoutflow-apt.log >&2; return 1; }
}

kokkos_has_openmp() {
  local cfg="$1/include/KokkosCore_config.h"
  [ -f "$cfg" ] && grep -q '^#define KOKKOS_ENABLE_OPENMP' "$cfg"
}

# Writes deb-src twins of the machine's own apt sources (deb822 *.sources and one-line *.list)
# into folder $1/sources.list.d.
make_src_lists() {
  local dir="$1/sources.list.d"
  mkdir -p "$dir"
  local f n=0
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    sed -E 's/^Types:.*/Types: deb-src/' "$f" > "$dir/src$n.sources"; n=$((n+1))
  done
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    grep -E '^[[:space:]]*deb[[:space:]]' "$f" | sed -E 's/^[[:space:]]*deb[[:space:]]/deb-src /' > "$dir/src$n.list" || true
    n=$((n+1))
  done
}

fetch_kokkos_source() {
  # -> echoes the path of an extracted packages/kokkos folder
  local out="$SRC_CACHE/kokkos-3.4.01"
  if [ -f "$out/CMakeLists.txt" ]; then echo "$out"; return 0; fi
  # offline (a GPU machine): the copy --cuda / --vendor-src left in the repository
  if [ -f "$VENDOR_DIR/CMakeLists.txt" ]; then
    say "using the Kokkos source in ${VENDOR_DIR#"$REPO_ROOT"/}"
    echo "$VENDOR_DIR"; return 0
  fi
  local tmp; tmp="$(mktemp -d)"
  mkdir -p "$tmp/lists/partial" "$tmp/archives/partial" "$tmp/dl"
  make_src_lists "$tmp"
  local aopt=(-o "Dir::Etc::SourceList=/dev/null" -o "Dir::Etc::SourceParts=$tmp/sources.list.d"
              -o "Dir::State::Lists=$tmp/lists" -o "Dir::Cache::Archives=$tmp/archives"
              -o "APT::Sandbox::User=root")
  say "fetching the Debian source package 'trilinos' (Kokkos 3.4.01 is inside) ..."
  apt-get "${aopt[@]}" update -qq >&2 || { rm -rf "$tmp"; return 1; }
  ( cd "$tmp/dl" && apt-get "${aopt[@]}" source --download-only trilinos >&2 ) || { rm -rf "$tmp"; return 1; }
  local tarball; tarball="$(ls "$tmp"/dl/trilinos_*.orig.tar.* 2>/dev/null | head -n1)"
  [ -n "$tarball" ] || { rm -rf "$tmp"; return 1; }
  say "extracting */packages/kokkos/* from $(basename "$tarball")"
  mkdir -p "$tmp/x"
  tar -xf "$tarball" -C "$tmp/x" --wildcards '*/packages/kokkos/*' >&2
  local kdir; kdir="$(ls -d "$tmp"/x/*/packages/kokkos | head -n1)"
  mkdir -p "$SRC_CACHE"; rm -rf "$out"; mv "$kdir" "$out"
  rm -rf "$tmp"
  echo "$out"
}

build_kokkos_openmp() {
  if kokkos_has_openmp "$KOKKOS_PREFIX"; then say "Kokkos (OpenMP) already in $KOKKOS_PREFIX"; return 0; fi
  local src
  if ! src="$(fetch_kokkos_source)"; then return 1; fi
  local bld; bld="$(mktemp -d)"
  say "building Kokkos 3.4.01 (OpenMP + Serial) into $KOKKOS_PREFIX"
  cmake -S "$src" -B "$bld" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$KOKKOS_PREFIX" \
        -DCMAKE_CXX_STANDARD=17 -DCMAKE_CXX_EXTENSIONS=OFF -DCMAKE_POSITION_INDEPENDENT_CODE=ON \
        -DKokkos_ENABLE_OPENMP=ON -DKokkos_ENABLE_SERIAL=ON -DKokkos_ENABLE_TESTS=OFF >"$bld/configure.log" 2>&1 \
    || { cat "$bld/configure.log" >&2; return 1; }
  cmake --build "$bld" -j "$JOBS" >"$bld/build.log" 2>&1 || { tail -50 "$bld/build.log" >&2; return 1; }
  cmake --install "$bld" >/dev/null
  rm -rf "$bld"
  kokkos_has_openmp "$KOKKOS_PREFIX"
}

# --- CUDA (opt-in) ------------------------------------------------------------------------

find_nvcc() {
  local n; n="$(command -v nvcc 2>/dev/null || true)"
  if [ -z "$n" ] && [ -x /usr/local/cuda/bin/nvcc ]; then n=/usr/local/cuda/bin/nvcc; fi
  [ -n "$n" ] && echo "$n"
}

# kokkos_has_cuda PREFIX [ARCH]: a Kokkos with CUDA (built for Kokkos arch ARCH) is installed there
kokkos_has_cuda() {
  local cfg="$1/include/KokkosCore_config.h"
  [ -f "$cfg" ] && grep -Eq '^#define KOKKOS_ENABLE_CUDA([[:space:]]|$)' "$cfg" || return 1
  [ -z "${2:-}" ] || grep -Eq "^#define KOKKOS_ARCH_$2([[:space:]]|\$)" "$cfg"
}

# Copies the pristine Kokkos source into third_party_src/ (ignored by git) once.
vendor_source() {
  local src="$1"
  [ "$src" = "$VENDOR_DIR" ] && return 0
  if [ -f "$VENDOR_DIR/CMakeLists.txt" ]; then return 0; fi
  say "copying the Kokkos source into ${VENDOR_DIR#"$REPO_ROOT"/} (for perf/gpu.sh)"
  mkdir -p "$(dirname "$VENDOR_DIR")"
  rm -rf "$VENDOR_DIR.tmp.$$"
  cp -a "$src" "$VENDOR_DIR.tmp.$$" && mv "$VENDOR_DIR.tmp.$$" "$VENDOR_DIR"
}

apply_patch() {  # apply_patch DIR PATCHFILE
  if command -v patch >/dev/null 2>&1; then
    patch -p1 -N -s -d "$1" -i "$2" >&2
  else
    git -C "$1" apply -p1 "$2" >&2
  fi
}

build_kokkos_cuda() {
  # returns 0 built/present, 1 failed, 2 skipped (no nvcc)
  local nvcc
  if ! nvcc="$(find_nvcc)"; then
    say "nvcc not found (neither on PATH nor /usr/local/cuda/bin/nvcc): skipping the CUDA Kokkos"
    return 2
  fi
  export PATH="$(dirname "$nvcc"):$PATH"   # nvcc_wrapper calls the nvcc on PATH
  if kokkos_has_cuda "$CUDA_PREFIX" "$CUDA_ARCH"; then
    say "Kokkos (CUDA, $CUDA_ARCH) already in $CUDA_PREFIX"; return 0
  fi
  local sm="sm_${CUDA_ARCH//[!0-9]/}"
  case "$sm" in sm_[0-9][0-9]) ;; *) say "SPOUTFLOW_CUDA_ARCH=$CUDA_ARCH is not a Kokkos GPU arch (e.g. AMPERE80)"; return 1;; esac
  local src
  if ! src="$(fetch_kokkos_source)"; then say "no Kokkos source (Debian's trilinos) could be fetched"; return 1; fi
  vendor_source "$src"
  local work; work="$(mktemp -d)"
  cp -a "$src" "$work/src" || { rm -rf "$work"; return 1; }
  local p
  for p in "$PATCH_DIR"/kokkos-3.4.01-*.patch; do
    say "patch: $(basename "$p")"
    apply_patch "$work/src" "$p" || { say "patch $(basename "$p") does not apply"; rm -rf "$work"; return 1; }
  done
  # nvcc_wrapper's built-in default (sm_35) is rejected by CUDA 13
  sed -i -E "s/^default_arch=\"sm_[0-9]+\"/default_arch=\"$sm\"/" "$work/src/bin/nvcc_wrapper"
  grep -q "^default_arch=\"$sm\"" "$work/src/bin/nvcc_wrapper" || { say "could not set nvcc_wrapper's default arch"; rm -rf "$work"; return 1; }
  # the compiler Kokkos records (and its launcher redirects to) must outlive the build tree
  rm -rf "$CUDA_PREFIX"; mkdir -p "$CUDA_PREFIX/bin"
  install -m 0755 "$work/src/bin/nvcc_wrapper" "$CUDA_PREFIX/bin/nvcc_wrapper" || { rm -rf "$work"; return 1; }
  say "building Kokkos 3.4.01 (CUDA $("$nvcc" --version | sed -n 's/.*release \([0-9.]*\).*/\1/p'), $CUDA_ARCH, + Serial) into $CUDA_PREFIX"
  local t0=$SECONDS
  cmake -S "$work/src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$CUDA_PREFIX" \
        -DCMAKE_CXX_COMPILER="$CUDA_PREFIX/bin/nvcc_wrapper" \
        -DCMAKE_CXX_STANDARD=17 -DCMAKE_CXX_EXTENSIONS=OFF \
        -DKokkos_ENABLE_CUDA=ON -DKokkos_ENABLE_CUDA_LAMBDA=ON -DKokkos_ARCH_"$CUDA_ARCH"=ON \
        -DKokkos_ENABLE_SERIAL=ON -DKokkos_ENABLE_TESTS=OFF >"$work/configure.log" 2>&1 \
    || { cat "$work/configure.log" >&2; rm -rf "$work"; return 1; }
  cmake --build "$work/build" -j "$JOBS" >"$work/build.log" 2>&1 || { tail -50 "$work/build.log" >&2; rm -rf "$work"; return 1; }
  cmake --install "$work/build" >/dev/null || { rm -rf "$work"; return 1; }
  rm -rf "$work"
  say "Kokkos (CUDA) built in $((SECONDS - t0)) s"
  kokkos_has_cuda "$CUDA_PREFIX" "$CUDA_ARCH"
}

main_cuda() {
  if [ -n "${Kokkos_ROOT:-}" ]; then
    if kokkos_has_cuda "$Kokkos_ROOT"; then
      say "Kokkos_ROOT=$Kokkos_ROOT has CUDA: using it, building none"; echo "$Kokkos_ROOT"; return 0
    fi
    say "Kokkos_ROOT=$Kokkos_ROOT has no CUDA: ignoring it for --cuda"
  fi
  local rc=0
  build_kokkos_cuda || rc=$?
  case $rc in
    0) echo "$CUDA_PREFIX" ;;
    2) return 0 ;;
    *) say "ERROR: could not build Kokkos with CUDA (see above)"; return 1 ;;
  esac
}

main() {
  local mode=openmp
  local a
  for a in "$@"; do
    case "$a" in
      --cuda) mode=cuda ;;
      --vendor-src) mode=vendor ;;
      -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' >&2; return 0 ;;
      *) say "unknown argument: $a (try --help)"; return 2 ;;
    esac
  done
  install_packages
  if [ "$mode" = vendor ]; then
    local src; src="$(fetch_kokkos_source)" || { say "no Kokkos source could be fetched"; return 1; }
    vendor_source "$src"; echo "$VENDOR_DIR"; return 0
  fi
  if [ "$mode" = cuda ]; then main_cuda; return; fi
  if [ -n "${Kokkos_ROOT:-}" ]; then
    say "Kokkos_ROOT=$Kokkos_ROOT given: using that Kokkos, building none"
    echo "$Kokkos_ROOT"
    return 0
  fi
  if build_kokkos_openmp; then
    echo "$KOKKOS_PREFIX"
  else
    warn "could not build Kokkos with OpenMP from Debian's trilinos source package.
  Falling back to Debian's binary libtrilinos-kokkos-dev, which is SERIAL ONLY:
  everything builds and the tests pass, but kernels run on one thread."
    if [ "${SPOUTFLOW_SKIP_APT:-0}" != 1 ]; then
      $SUDO apt-get install -y -qq --no-install-recommends libtrilinos-kokkos-dev >&2
    fi
    echo "/usr"
  fi
}
main "$@"
