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
# The AddressSanitizer of Debian's GCC 12 may fail to map its shadow memory under more than 28
# bits of mmap randomisation (some recent kernels default to 32): lower it where we may (root).
rnd=/proc/sys/vm/mmap_rnd_bits
if [ -r "$rnd" ] && [ "$(cat "$rnd")" -gt 28 ]; then
  was="$(cat "$rnd")"
  if { echo 28 > "$rnd"; } 2>/dev/null; then
    echo "[sanitize] vm.mmap_rnd_bits $was -> 28 for AddressSanitizer" >&2
  else
    echo "[sanitize] vm.mmap_rnd_bits is $was (> 28) and cannot be lowered here: AddressSanitizer may fail to start" >&2
  fi
fi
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
