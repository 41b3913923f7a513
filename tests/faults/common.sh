# Shared by the fault scripts (docs/reliability.md, "Faults"): the commands'
# folder, a scratch folder removed on exit, and comparisons of output trees.
# Sourced with the build's bin/ folder as $1.
set -euo pipefail
bin="$(cd "${1:?usage: $0 BUILD/bin}" && pwd)"
for c in fbd-simulate fbd-build-dataset fbd-train fbd-measure fbd-eval; do
  [[ -x "$bin/$c" ]] || { echo "error: $bin/$c is not built" >&2; exit 1; }
done
work="$(mktemp -d "${TMPDIR:-/tmp}/fbd_faults.XXXXXX")"
cleanup_hooks=()
cleanup() {
  local h
  for h in "${cleanup_hooks[@]+"${cleanup_hooks[@]}"}"; do eval "$h" || true; done
  [[ -n "${FBD_KEEP_TEST_FILES:-}" ]] && { echo "kept: $work" >&2; return; }
  rm -rf "$work"
}
trap cleanup EXIT
export OMP_WAIT_POLICY=PASSIVE

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# Millisecond clock.
now_ms() { date +%s%3N; }

# "<md5>  <path>" for every file under a final name (not a .tmp-* temporary),
# sorted, paths relative to the tree.
final_files() {
  (cd "$1" && find . -type f ! -name '.tmp-*' -printf '%P\n' | LC_ALL=C sort |
    while IFS= read -r f; do md5sum "$f"; done)
}

# Fails unless both trees hold the same files under final names, byte for byte.
same_tree() {
  local a="$1" b="$2" what="$3"
  diff <(final_files "$a") <(final_files "$b") >"$work/tree.diff" ||
    { cat "$work/tree.diff" >&2; fail "$what: $b differs from $a"; }
}

# Fails unless every file under a final name in `partial` is also in
# `reference`, byte for byte: what a killed run left complete is complete,
# nothing half-written carries a final name. Files named in $3 (a regex) are
# skipped (they legitimately grow between runs).
complete_subset() {
  local reference="$1" partial="$2" skip="${3:-^$}" f
  while IFS= read -r f; do
    [[ "$f" =~ $skip ]] && continue
    [[ -f "$reference/$f" ]] || fail "$partial/$f is not an output of the uninterrupted run"
    cmp -s "$reference/$f" "$partial/$f" || fail "$partial/$f differs from the uninterrupted run's (half-written?)"
  done < <(cd "$partial" && find . -type f ! -name '.tmp-*' -printf '%P\n')
}

temporaries() { find "$1" -type f -name '.tmp-*' | wc -l; }

# inventory_row COMMAND BAD_INPUT EXIT LOG: one row of the bad-input
# inventory (docs/reliability.md) from what the command printed: its first
# "error:" line, the scratch folder's path shortened to "…/".
inventory_row() {
  local msg
  msg="$(grep -m 1 -E '^error: ' "$4" | sed -e "s|$work/|…/|g" -e 's/|/\\|/g' | cut -c1-200)"
  printf '| %s | %s | `%s` | %s |\n' "$1" "$2" "$msg" "$3" >>"${FBD_INVENTORY:-$work/inventory.md}"
}
