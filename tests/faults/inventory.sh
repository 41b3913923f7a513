#!/usr/bin/env bash
# Prints docs/reliability.md's bad-input inventory: runs bad-input.sh and
# disk-full.sh (each checks its cases) and lists every case they ran with
# the message the user saw and the exit code.
#   tests/faults/inventory.sh BUILD/bin > inventory.md
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rows="$(mktemp)"
trap 'rm -f "$rows"' EXIT
FBD_INVENTORY="$rows" bash "$here/bad-input.sh" "$@" >&2
FBD_INVENTORY="$rows" bash "$here/disk-full.sh" "$@" >&2
echo "$(wc -l <"$rows") distinct cases, from \`tests/faults/inventory.sh build/bin\`:"
echo
echo "| command | bad input | what the user sees | exit |"
echo "|---|---|---|---|"
cat "$rows"
