#!/usr/bin/env bash
# mutate.sh: the mutation harness (issue 20): applies each mutation of tools/mutations.txt in
# turn, rebuilds, runs the tests that should catch it and restores the source. Not for CI.
#   tools/mutate.sh --list                 the catalogue (and entries whose text no longer matches)
#   tools/mutate.sh --only ID[,ID] [--build DIR] [--full] [--timeout S]
# See tools/mutate.sh --help. Needs /usr/bin/python3 (the standard library only).
set -euo pipefail
exec /usr/bin/python3 "$(dirname "$0")/mutate.py" "$@"
