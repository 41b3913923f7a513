#!/usr/bin/env bash
# What the depth task's augmentations do on a store: trains the depth regressor
# (quick profile) with each augmentation switched off in turn, over a few
# seeds, and tabulates the validation error of the kept epoch.
#   scripts/train-augmentation.sh STORE OUT [SEEDS=1,2]
# OUT/summary.md gets the table (docs/training.md quotes it).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FBD_BUILD_DIR:-$root/build}"
store="${1:?usage: train-augmentation.sh STORE OUT [SEEDS]}"
out="${2:?usage: train-augmentation.sh STORE OUT [SEEDS]}"
IFS=, read -ra seeds <<<"${3:-1,2}"
mkdir -p "$out"
declare -A variants=(
  [all]=""
  [no-shift]="--augment-shift-samples 0"
  [no-gain]="--augment-gain-db 0"
  [none]="--augment-shift-samples 0 --augment-gain-db 0"
  [plus-noise]="--augment-noise-snr-db 20"
)
for name in all no-shift no-gain none plus-noise; do
  for seed in "${seeds[@]}"; do
    # shellcheck disable=SC2086
    "$build/bin/fbd-train" depth --profile quick --data "$store" --out "$out/$name-seed$seed" \
      --seed "$seed" ${variants[$name]} --quiet
  done
done
/usr/bin/python3 - "$out" "${seeds[@]}" <<'PY'
import csv, math, statistics, sys
from pathlib import Path
out, seeds = Path(sys.argv[1]), sys.argv[2:]
print_lines = ["Depth regressor, fbd-train --profile quick, validation error of the kept epoch "
               f"(median over seeds {', '.join(seeds)}); made by scripts/train-augmentation.sh.", "",
               "| augmentation | val median abs err (m) | val p75 abs err (m) | val median abs rel |",
               "|---|---|---|---|"]
for name in ["all", "no-shift", "no-gain", "none", "plus-noise"]:
    vals = []
    for seed in seeds:
        rows = list(csv.DictReader(open(out / f"{name}-seed{seed}" / "metrics.csv")))
        best = min(rows, key=lambda r: float(r["val_loss"]))
        vals.append((float(best["val_median_abs_err_m"]), float(best["val_p75_abs_err_m"]),
                     float(best["val_median_abs_rel"])))
    med = [statistics.median(v[i] for v in vals) for i in range(3)]
    print_lines.append(f"| {name} | {med[0]:.2f} | {med[1]:.2f} | {med[2]:.3f} |")
(out / "summary.md").write_text("\n".join(print_lines) + "\n")
print("\n".join(print_lines))
PY
