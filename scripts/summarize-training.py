#!/usr/bin/env python3
"""Summarizes fbd-train runs as Markdown: per run, the epochs it trained, its
time, and the metrics of the epoch whose model it kept (the best validation
loss). Usage: summarize-training.py RUN [RUN ...] > training.md"""
import csv
import math
import re
import sys
from pathlib import Path

# The metrics worth a column, per task (metrics.csv has more).
COLUMNS = {
    "audio": ["material_accuracy"],
    "mavnet": ["accuracy", "precision", "recall", "mask_iou", "accuracy_kind1",
               "accuracy_kind2", "accuracy_multi_similar", "accuracy_multi_different"],
    "depth": ["median_abs_err_m", "p75_abs_err_m", "median_abs_rel", "median_abs_err_m_240fps",
              "median_abs_err_m_120fps", "median_abs_err_m_60fps", "median_abs_err_m_30fps"],
    "monodepth": ["abs_rel", "sq_rel", "rmse_m", "rmse_log", "delta1", "delta2", "delta3"],
}


def number(text):
    try:
        v = float(text)
    except ValueError:
        return math.nan
    return v


def fmt(v):
    if math.isnan(v):
        return "–"
    return f"{v:.3g}" if abs(v) < 100 else f"{v:.0f}"


def task_of(run):
    config = (run / "config.toml").read_text()
    m = re.search(r'^task = "(\w+)"', config, re.M)
    return m.group(1) if m else "?"


def start_of(run, task):
    """Monodepth2's start (the study's came from KITTI): its --init file, or scratch."""
    if task != "monodepth":
        return ""
    m = re.search(r'^init = "(.*)"', (run / "config.toml").read_text(), re.M)
    init = m.group(1) if m else ""
    return "; started from " + init if init else "; trained from scratch (no --init weights)"


def main():
    runs = [Path(p) for p in sys.argv[1:]]
    print("Simulated data (the quick store of scripts/quickstart.sh), fbd-train --profile quick on 2 CPU")
    print("cores; validation recordings are carved from the training split. Made by")
    print("scripts/train-quickstart.sh.\n")
    for run in runs:
        task = task_of(run)
        rows = list(csv.DictReader(open(run / "metrics.csv")))
        if not rows:
            continue
        best = min(rows, key=lambda r: number(r["val_loss"]) if not math.isnan(number(r["val_loss"]))
                   else number(r["train_loss"]))
        seconds = sum(number(r["seconds"]) + number(r["val_seconds"]) for r in rows)
        cols = [c for c in COLUMNS.get(task, []) if "val_" + c in best]
        print(f"**{task}** ({run.name}): {len(rows)} epochs in {seconds:.0f} s, "
              f"{fmt(number(rows[-1]['train_samples']))} training rows an epoch; "
              f"kept epoch {fmt(number(best['epoch']))}{start_of(run, task)}.\n")
        print("| | loss | " + " | ".join(cols) + " |")
        print("|---" * (len(cols) + 2) + "|")
        for split in ("train", "val"):
            cells = [fmt(number(best[f"{split}_loss"]))] + [fmt(number(best[f"{split}_{c}"])) for c in cols]
            print(f"| {split} | " + " | ".join(cells) + " |")
        print()


if __name__ == "__main__":
    main()
