#!/usr/bin/env bash
# soak.sh: >= 10^9 particle-steps at the extremes and the energy check at e = 1 (perf/soak.py
# says what and why; results in perf/RESULTS.md 19). Not run by CI: the defaults take hours on 2
# cores (9e3 to 6e6 particle-steps/s at these time steps); --particles and --steps shrink it.
#   perf/soak.sh [--cli build/release/bin/spoutflow] [--out DIR] [--quick] ...
exec /usr/bin/python3 "$(dirname "$0")/soak.py" "$@"
