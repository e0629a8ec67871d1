#!/usr/bin/env bash
# sanitize.sh: the test suite under AddressSanitizer + UndefinedBehaviorSanitizer (the `debug`
# preset: -O1 -g, every UBSan report fatal), as .ci/run does. Any report ends the process that met
# it with a non-zero exit, which fails its test. Needs tools/bootstrap.sh's Kokkos (set up here).
#   tools/sanitize.sh            build build/debug and run `ctest --preset debug` (every test)
#   tools/sanitize.sh -R REGEX   only the tests matching REGEX (ctest's -R)
set -euo pipefail
cd "$(dirname "$0")/.."
kokkos_prefix="$(tools/bootstrap.sh)"
cmake --preset debug -DKokkos_ROOT="$kokkos_prefix" > build-debug-configure.log 2>&1 || { cat build-debug-configure.log >&2; exit 1; }
rm -f build-debug-configure.log
# the CLI and the tests: every source file of the engine, no benchmark
cmake --build --preset debug --target spoutflow spoutflow_tests
ctest --preset debug "$@"
