#!/usr/bin/python3
"""Plots an evaluation's results: errors.png and cdf.png beside the CSVs.

Usage: /usr/bin/python3 scripts/plot-eval.py [--simulated] RESULTS_DIR [RESULTS_DIR ...]

For each folder (the rest still run where one lacks a file), reads
RESULTS_DIR/summary.csv (write_summary_csv) and RESULTS_DIR/per_event.csv
(write_event_rows) and writes
  errors.png  median error per group, one bar per method, p25-p75 error bars
              (the study's bar charts);
  cdf.png     for metric depth, the CDF of abs_err_m per method, all groups
              pooled; for metric video_time, the CDF of |t_video_est -
              t_video_true| in ms per frame rate.
For metric correspondence (write_correspondence_experiment: summary.csv and
pairs.csv) it writes instead
  precision_recall.png  MAVNet's precision and recall per pair set;
for metric scene_depth (maps.csv only)
  maps.png    abs_rel and delta < 1.25 on the LiDAR pixels per network variant
              (as it is, anchored on the impacts, LiDAR-aligned) and distance band.
Groups and methods without estimates are left out. Run it with Debian's
/usr/bin/python3 (python3-numpy, python3-matplotlib), not a virtualenv's.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")  # no display on the build machines
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def number(text):
    """The float in a cell, or None for an empty cell."""
    text = (text or "").strip()
    return float(text) if text else None


def truthy(text):
    return (text or "").strip().lower() in ("1", "true", "yes")


def in_order(values):
    """Distinct values in the order first met (the table's order)."""
    seen = []
    for v in values:
        if v not in seen:
            seen.append(v)
    return seen


def metric_of(summary):
    if summary and "metric" in summary[0]:
        return summary[0]["metric"]
    # An older summary without the column: video timing has no depth estimates.
    has_depth = any(int(r.get("n") or 0) > 0 for r in summary)
    has_video = any(int(r.get("video_n") or 0) > 0 for r in summary)
    return "video_time" if has_video and not has_depth else "depth"


def title_of(summary, what, simulated):
    name = summary[0]["experiment"] if summary else "evaluation"
    return f"{name}: {what}" + (" (simulated data)" if simulated else "")


def empty_plot(path, title):
    fig, ax = plt.subplots(figsize=(6, 3))
    ax.text(0.5, 0.5, "no estimates to plot", ha="center", va="center")
    ax.set_axis_off()
    ax.set_title(title)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_errors(summary, metric, simulated, path):
    if metric == "video_time":
        keys, unit, what = ("video_median_ms", "video_p25_ms", "video_p75_ms"), "ms", "video time error"
    else:
        keys, unit, what = ("median_m", "p25_m", "p75_m"), "m", "depth error"
    title = title_of(summary, what, simulated)
    cells = {}
    for r in summary:
        med, lo, hi = (number(r.get(k)) for k in keys)
        if med is not None:
            cells[(r["group"], r["method"])] = (med, lo, hi)
    groups = [g for g in in_order(r["group"] for r in summary) if any(k[0] == g for k in cells)]
    methods = [m for m in in_order(r["method"] for r in summary) if any(k[1] == m for k in cells)]
    if not cells:
        empty_plot(path, title)
        return
    width = 0.8 / len(methods)
    x = np.arange(len(groups))
    fig, ax = plt.subplots(figsize=(max(5, 1.2 * len(groups) + 2), 4))
    for i, m in enumerate(methods):
        pos, med, err = [], [], [[], []]
        for j, g in enumerate(groups):
            if (g, m) not in cells:
                continue  # this method measured nothing in this group
            v, lo, hi = cells[(g, m)]
            pos.append(x[j] - 0.4 + width * (i + 0.5))
            med.append(v)
            err[0].append(v - lo if lo is not None else 0)
            err[1].append(hi - v if hi is not None else 0)
        ax.bar(pos, med, width, yerr=err, capsize=3, label=m, edgecolor="black", linewidth=0.5)
    ax.set_xticks(x)
    ax.set_xticklabels(groups)
    ax.set_ylabel(f"median absolute error ({unit})")
    ax.set_xlabel("group")
    ax.grid(axis="y", alpha=0.3)
    ax.set_axisbelow(True)
    ax.legend()
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def abs_err_m(row):
    if number(row.get("abs_err_m")) is not None:
        return number(row["abs_err_m"])
    est, d = number(row.get("est_m")), number(row.get("distance_m"))
    return abs(est - d) if est is not None and d is not None else None


def video_err_ms(row):
    est, true = number(row.get("t_video_est_s")), number(row.get("t_video_true_s"))
    return abs(est - true) * 1000 if est is not None and true is not None else None


def plot_cdf(summary, events, metric, simulated, path):
    methods = in_order(r["method"] for r in summary) or in_order(r["method"] for r in events)
    events = [r for r in events if r["method"] in methods]
    curves = []  # (label, sorted values, style)
    if metric == "video_time":
        what, unit = "CDF of |video time error|", "ms"
        rates = sorted({int(r["fps"]) for r in events}, reverse=True)
        several = len(methods) > 1
        dashes = ["-", "--", ":", "-."]
        for i, m in enumerate(methods):
            for j, fps in enumerate(rates):
                v = [video_err_ms(r) for r in events if r["method"] == m and int(r["fps"]) == fps]
                v = sorted(e for e in v if e is not None)
                if v:
                    # One colour per rate, one dash per method, so the rates read across methods.
                    style = {"color": f"C{j % 10}", "linestyle": dashes[i % len(dashes)]}
                    curves.append((f"{m} @ {fps} fps" if several else f"{fps} fps", v, style))
    else:
        what, unit = "CDF of absolute depth error", "m"
        for m in methods:
            v = sorted(e for e in (abs_err_m(r) for r in events if r["method"] == m) if e is not None)
            if v:
                curves.append((m, v, {}))
    title = title_of(summary, what, simulated)
    if not curves:
        empty_plot(path, title)
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    for label, v, style in curves:
        y = np.arange(1, len(v) + 1) / len(v)
        ax.step(v, y, where="post", label=f"{label} (n={len(v)})", **style)
    ax.set_xlabel(f"absolute error ({unit})")
    ax.set_ylabel("fraction of events")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_precision_recall(summary, simulated, path):
    """Precision and recall per pair set (the study's correspondence figure)."""
    title = title_of(summary, "audio-visual correspondence", simulated)
    sets = [r for r in summary if int(r.get("n") or 0) > 0]
    if not sets:
        empty_plot(path, title)
        return
    x = np.arange(len(sets))
    fig, ax = plt.subplots(figsize=(1.6 * len(sets) + 2, 3.5))
    for k, (key, label) in enumerate((("precision", "precision"), ("recall", "recall"))):
        # An undefined ratio (nothing called valid, no valid pairs) draws no bar.
        values = [number(r.get(key)) for r in sets]
        heights = [100 * v if v is not None else 0 for v in values]
        ax.bar(x + (k - 0.5) * 0.38, heights, 0.38, label=label)
    ax.set_xticks(x)
    ax.set_xticklabels([f"{r['set']}\n(n={r['n']})" for r in sets])
    ax.set_ylabel("%")
    ax.set_ylim(0, 105)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_maps(rows, simulated, path):
    bands = [("all", 0, 1e9), ("< 10 m", 0, 10), ("10-30 m", 10, 30), ("> 30 m", 30, 1e9)]
    variants = in_order(r["method"] for r in rows)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    width = 0.8 / max(1, len(variants))
    for k, (metric, label) in enumerate((("abs_rel", "abs_rel (lower is better)"),
                                         ("delta1", "share with \u03b4 < 1.25 (higher is better)"))):
        ax = axes[k]
        for i, v in enumerate(variants):
            means = []
            for _, lo, hi in bands:
                vals = [float(r[metric]) for r in rows
                        if r["method"] == v and lo <= float(r["distance_m"]) < hi]
                means.append(np.mean(vals) if vals else np.nan)
            ax.bar(np.arange(len(bands)) + i * width, means, width, label=v)
        ax.set_xticks(np.arange(len(bands)) + width * (len(variants) - 1) / 2)
        ax.set_xticklabels([b[0] for b in bands])
        ax.set_ylabel(label)
    axes[0].legend(fontsize=7)
    fig.suptitle("Scene depth on the LiDAR pixels" + (" (simulated data)" if simulated else ""))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_results_dir(results_dir, simulated_flag):
    """Draws one experiment's plots; returns 0, or 2 for a missing file."""
    summary_path = os.path.join(results_dir, "summary.csv")
    if os.path.exists(summary_path):
        summary = read_csv(summary_path)
        # Per-pair tables have a set column; per-event ones of the same metric
        # (an fbd-eval that does not score pairs yet) are plotted as below.
        if metric_of(summary) == "correspondence" and summary and "set" in summary[0]:
            plot_precision_recall(summary, simulated_flag,
                                  os.path.join(results_dir, "precision_recall.png"))
            return 0
    maps_path = os.path.join(results_dir, "maps.csv")
    if not os.path.exists(summary_path) and os.path.exists(maps_path):
        rows = read_csv(maps_path)
        if rows:
            plot_maps(rows, simulated_flag, os.path.join(results_dir, "maps.png"))
        return 0
    paths = {n: os.path.join(results_dir, n) for n in ("summary.csv", "per_event.csv")}
    for path in paths.values():
        if not os.path.exists(path):
            print(f"error: {path}: no such file", file=sys.stderr)
            return 2
    summary = read_csv(paths["summary.csv"])
    events = read_csv(paths["per_event.csv"])
    simulated = simulated_flag or any(truthy(r.get("simulated")) for r in summary)
    metric = metric_of(summary)
    plot_errors(summary, metric, simulated, os.path.join(results_dir, "errors.png"))
    plot_cdf(summary, events, metric, simulated, os.path.join(results_dir, "cdf.png"))
    return 0


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results_dir", nargs="+",
                   help="folders with summary.csv and per_event.csv (one per experiment)")
    p.add_argument("--simulated", action="store_true",
                   help="say in the titles that the data are simulated")
    args = p.parse_args(argv)
    # One process for every folder: matplotlib's import is most of a plot's time.
    code = 0
    for results_dir in args.results_dir:
        code = max(code, plot_results_dir(results_dir, args.simulated))
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
