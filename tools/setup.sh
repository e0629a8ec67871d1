#!/usr/bin/env bash
# setup.sh: from a fresh Debian machine to a built spoutflow: Debian packages and Kokkos
# (tools/bootstrap.sh), then configure and build the `release` preset. Idempotent.
#   Kokkos_ROOT=/path/to/kokkos tools/setup.sh    build against your own Kokkos instead
set -euo pipefail
cd "$(dirname "$0")/.."
kokkos_prefix="$(tools/bootstrap.sh)"
echo "[setup] Kokkos: $kokkos_prefix" >&2
cmake --preset release -DKokkos_ROOT="$kokkos_prefix" > build-configure.log 2>&1 || { cat build-configure.log >&2; exit 1; }
rm -f build-configure.log
cmake --build --preset release
echo "[setup] built: build/release/bin/spoutflow" >&2
