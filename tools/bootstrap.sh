#!/usr/bin/env bash
# spoutflow bootstrap: installs the Debian packages the build needs and builds Kokkos 3.4.01
# (OpenMP + Serial) from Debian's `trilinos` source package into a cache prefix.
# Idempotent: a second run only checks and returns in seconds.
#
#   tools/bootstrap.sh            packages + Kokkos (OpenMP)   -> prints the Kokkos prefix
#   SPOUTFLOW_CACHE=DIR           where Kokkos is built/installed (default ~/.cache/spoutflow)
#   SPOUTFLOW_SKIP_APT=1          do not call apt-get (packages already present)
#   Kokkos_ROOT=DIR               use your own Kokkos (3.4, 4.x or 5.x); nothing is built
#
# Never writes a host name anywhere: the deb-src entries are derived from this machine's own
# apt configuration in a temporary folder.
set -euo pipefail

CACHE="${SPOUTFLOW_CACHE:-${HOME:-/root}/.cache/spoutflow}"
KOKKOS_PREFIX="$CACHE/kokkos-3.4.01-openmp"
SRC_CACHE="$CACHE/src"
JOBS="$(nproc 2>/dev/null || echo 2)"

say()  { printf '[bootstrap] %s\n' "$*" >&2; }
warn() { printf '\n[bootstrap] WARNING: %s\n\n' "$*" >&2; }

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

PKGS=(build-essential cmake pkg-config git xz-utils dpkg-dev
      libeigen3-dev libhdf5-dev hdf5-tools catch2 libtomlplusplus-dev libcli11-dev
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

main() {
  install_packages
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
