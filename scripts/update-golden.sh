#!/usr/bin/env bash
# Regenerates tests/behaviour/golden/ with a pose binary (default build/bin/pose): for a
# change that is meant to alter mission behaviour. Say so, and why, in the commit.
#   scripts/update-golden.sh [POSE]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
pose="${1:-$root/build/bin/pose}"
tmp="$(mktemp -d)"
"$root/tests/behaviour/run_triples.sh" "$pose" "$tmp"
rm -rf "$root/tests/behaviour/golden"
(cd "$tmp" && find . -name metrics.json | while read -r f; do
  mkdir -p "$root/tests/behaviour/golden/$(dirname "$f")"
  python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); j.pop("compute",None); json.dump(j,open(sys.argv[2],"w"),indent=1)' \
    "$f" "$root/tests/behaviour/golden/$f"
done)
rm -rf "$tmp"
echo "golden metrics in tests/behaviour/golden/ from $pose"
