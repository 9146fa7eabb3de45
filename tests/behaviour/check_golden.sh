#!/usr/bin/env bash
# ctest pose_behaviour_golden: the missions of triples.txt give exactly the locked metrics.
#   tests/behaviour/check_golden.sh POSE OUT
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$2"
"$here/run_triples.sh" "$1" "$2"
python3 "$here/../../scripts/compare-metrics.py" "$here/golden" "$2"
