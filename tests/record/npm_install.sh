#!/usr/bin/env bash
# Installs the independent readers the recording tests use into PREFIX (the build folder's
# npm/), once: npm @mcap/core (the reference TypeScript MCAP reader), @foxglove/schemas
# (Foxglove's published JSON schemas) and ajv (a JSON Schema validator). Versions pinned.
#   npm_install.sh PREFIX
set -euo pipefail
prefix="$1"
want="@mcap/core@2.2.2 @foxglove/schemas@2.1.0 ajv@8.20.0"
stamp="$prefix/.pose-installed"
if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" && -d "$prefix/node_modules/@mcap/core" ]]; then exit 0; fi
command -v npm >/dev/null || { echo "npm is missing: run scripts/install-deps.sh (Debian's npm)" >&2; exit 1; }
mkdir -p "$prefix"
# shellcheck disable=SC2086  # one word per package
npm install --prefix "$prefix" --no-audit --no-fund --loglevel=error $want
echo "$want" >"$stamp"
