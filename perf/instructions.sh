#!/usr/bin/env bash
# perf/instructions.sh: instructions per particle-step of the push and per cell update of the
# lattice, counted by valgrind --tool=callgrind on one thread. Counts are exact and do not
# depend on the machine's load (timings do), so this is how perf/RESULTS.md shows that a kernel
# is compute-bound: instructions per unit of work x units/s = the instruction rate the cores
# sustain, against bytes per unit of work x units/s = the fraction of the bandwidth used.
# Each figure is the difference of two runs that differ only in their number of steps, so the
# set-up (injection, allocation, Kokkos start-up) cancels.
#
#   perf/instructions.sh [BUILD_DIR]     default build/release
#
# Use the default (SSE2) build: valgrind 3.19 does not decode AVX-512, so a native build
# (-march=native) stops with SIGILL under it. Takes about 2 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build/release}
command -v valgrind > /dev/null || { echo "perf/instructions.sh: valgrind not found (apt-get install valgrind)" >&2; exit 2; }
for exe in "$B/bin/spoutflow" "$B/bin/spoutflow_bench_lattice"; do
  [ -x "$exe" ] || { echo "perf/instructions.sh: $exe not built (cmake --build $B)" >&2; exit 2; }
done
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
export OMP_NUM_THREADS=1 OMP_PROC_BIND=false

# total instructions of one command under callgrind
count() {
  valgrind --tool=callgrind --callgrind-out-file="$TMP/cg.out" "$@" > "$TMP/log" 2>&1 ||
    { cat "$TMP/log" >&2; echo "perf/instructions.sh: failed: $*" >&2; exit 1; }
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$TMP/log"
}

N=10000 S1=100 S2=300
echo "# instructions (callgrind, 1 thread), $(date -u +%F), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "| kernel | configuration | work counted | instructions | per unit |"
echo "|:--|:--|--:|--:|--:|"
for prec in double float; do
  a=$(count "$B/bin/spoutflow" run scenes/wurster_analytic.toml -n $N --steps $S1 --warmup 0 --precision $prec --quiet --out "$TMP/o")
  b=$(count "$B/bin/spoutflow" run scenes/wurster_analytic.toml -n $N --steps $S2 --warmup 0 --precision $prec --quiet --out "$TMP/o")
  work=$((N * (S2 - S1)))
  printf '| push | wurster_analytic, %s, steps %d..%d of the bed from rest | %d particle-steps | %d | %.0f per particle-step |\n' \
    "$prec" $S1 $S2 $work $((b - a)) "$(awk -v a="$a" -v b="$b" -v w="$work" 'BEGIN { print (b - a) / w }')"
done
# a 48^3 closed cube (the bench's own geometry; its "bulk %" column says how much of it the
# sparse wall pass handles); the work is fluid cells x the difference in steps it reports
C=48
row() { grep -m1 '\^3 |' "$TMP/log" | awk -F'|' -v k="$1" '{gsub(/ /, "", $k); print $k}'; }
for prec in double float; do
  for smag in 0.1 0; do
    model="TRT + Smagorinsky"
    [ "$smag" = 0 ] && model="TRT alone"
    a=$(count "$B/bin/spoutflow_bench_lattice" --sizes $C --precision $prec --reps 1 --updates $((C * C * C * 10)) \
      --smagorinsky $smag --no-stream)
    fluid=$(row 4) s1=$(row 6)
    b=$(count "$B/bin/spoutflow_bench_lattice" --sizes $C --precision $prec --reps 1 --updates $((C * C * C * 30)) \
      --smagorinsky $smag --no-stream)
    s2=$(row 6)
    work=$((fluid * (s2 - s1)))
    printf '| lattice | %d^3 cube, %s, %s, steps %d..%d | %d cell updates | %d | %.0f per cell update |\n' \
      $C "$model" "$prec" "$s1" "$s2" $work $((b - a)) "$(awk -v a="$a" -v b="$b" -v w="$work" 'BEGIN { print (b - a) / w }')"
  done
done
