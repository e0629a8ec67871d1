#!/usr/bin/env bash
# sanitize.sh: the test suite under AddressSanitizer + UndefinedBehaviorSanitizer (the `debug`
# preset: -O2 -g1, every UBSan report fatal), as .ci/run does. Any report ends the process that met
# it with a non-zero exit, which fails its test. Needs tools/bootstrap.sh's Kokkos (set up here).
#   tools/sanitize.sh            build build/debug (every target) and run `ctest --preset debug`
#                                without the long validations tests/sanitizers/skip.txt names
#   tools/sanitize.sh --all      every test
#   tools/sanitize.sh -R REGEX   only the tests matching REGEX (any ctest options)
set -euo pipefail
cd "$(dirname "$0")/.."
kokkos_prefix="$(tools/bootstrap.sh)"
cmake --preset debug -DKokkos_ROOT="$kokkos_prefix" > build-debug-configure.log 2>&1 || { cat build-debug-configure.log >&2; exit 1; }
rm -f build-debug-configure.log
# the engine, the CLI, the tests and the benchmarks (perf.* checks their command lines)
cmake --build --preset debug
if [ "${1:-}" = "--all" ]; then
  shift
  exec ctest --preset debug "$@"
fi
[ "$#" -eq 0 ] || exec ctest --preset debug "$@"
# skip.txt: one regular expression per line, '#' comments; joined into one -E alternative
skip="$(grep -v '^[[:space:]]*\(#\|$\)' tests/sanitizers/skip.txt | paste -sd '|')"
[ -n "$skip" ] || { echo "sanitize.sh: tests/sanitizers/skip.txt names no test" >&2; exit 1; }
echo "[sanitize] leaving out the tests that tests/sanitizers/skip.txt names ($(grep -vc '^[[:space:]]*\(#\|$\)' tests/sanitizers/skip.txt) patterns)" >&2
exec ctest --preset debug -E "$skip"
