#!/usr/bin/python3
"""Summary table and plot of the video event accuracy run (bench-video-events.sh)."""
import csv
import statistics
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def main(out):
    out = Path(out)
    rows = list(csv.DictReader(open(out / "errors.csv")))
    proto = list(csv.DictReader(open(out / "protocol.csv")))
    fps_list = [240, 120, 60, 30]
    lines = ["# Video event accuracy (simulated clips)", ""]
    backend = rows[0]["flow_backend"] if rows else "?"
    clips = len({r["clip"] for r in rows})
    lines.append(f"Flow backend `{backend}`, {clips} clips, contacts of every body in view.")
    lines.append("Error = detected − true contact time; rates below 240 fps are decimated captures.")
    lines.append("")
    lines.append("| fps | rolling-shutter correction | contacts | detected | median abs error (ms) | p90 abs error (ms) | frame period (ms) |")
    lines.append("|---|---|---|---|---|---|---|")
    for fps in fps_list:
        for rs in ("1", "0"):
            sel = [r for r in rows if int(r["fps"]) == fps and r["rs_correction"] == rs]
            if not sel:
                continue
            errs = sorted(abs(float(r["error_ms"])) for r in sel if r["detected"] == "1")
            p90 = errs[int(0.9 * (len(errs) - 1))] if errs else float("nan")
            lines.append(f"| {fps} | {'on' if rs == '1' else 'off'} | {len(sel)} | {len(errs)} | "
                         f"{median(errs):.3f} | {p90:.3f} | {1000 / fps:.2f} |")
    lines += ["", "## By material and motion (240 and 30 fps, correction on)", "",
              "| group | fps | detected | median abs error (ms) |", "|---|---|---|---|"]
    for key in ("material", "motion"):
        for val in sorted({r[key] for r in rows}):
            for fps in (240, 30):
                sel = [abs(float(r["error_ms"])) for r in rows
                       if r[key] == val and int(r["fps"]) == fps and r["rs_correction"] == "1"
                       and r["detected"] == "1"]
                lines.append(f"| {key}={val} | {fps} | {len(sel)} | {median(sel):.3f} |")
    lines += ["", "## Study protocol: lower rates against the 240 fps estimate", "",
              "| fps | pairs | median abs diff vs 240 (ms) | improvement ratio (frame / diff) | study (ms) |",
              "|---|---|---|---|---|"]
    study = {30: 2.3, 60: 0.65, 120: 0.5}
    for fps in (120, 60, 30):
        d = [abs(float(r["diff_ms"])) for r in proto if int(r["fps"]) == fps]
        m = median(d)
        ratio = (1000 / fps) / m if d and m > 0 else float("nan")
        lines.append(f"| {fps} | {len(d)} | {m:.3f} | {ratio:.1f} | {study[fps]} |")
    (out / "summary.md").write_text("\n".join(lines) + "\n")

    fig, ax = plt.subplots(figsize=(6, 4))
    data = [[abs(float(r["error_ms"])) for r in rows if int(r["fps"]) == f
             and r["rs_correction"] == "1" and r["detected"] == "1"] for f in fps_list]
    ax.boxplot([d if d else [float("nan")] for d in data], labels=[str(f) for f in fps_list],
               showfliers=True)
    ax.set_yscale("log")
    ax.set_xlabel("frame rate (fps)")
    ax.set_ylabel("|detected − true contact| (ms)")
    ax.set_title(f"Video event error per frame rate ({backend})")
    ax.axhline(0.25, ls="--", lw=0.8, color="g")
    ax.axhline(1.0, ls=":", lw=0.8, color="r")
    fig.tight_layout()
    fig.savefig(out / "error_per_fps.png", dpi=120)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/video-events")
