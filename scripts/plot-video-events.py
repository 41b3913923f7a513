#!/usr/bin/python3
"""Summary table and plot of the video event accuracy run (bench-video-events.sh)."""
import csv
import json
import statistics
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def builder_section(out):
    """fbd-build-dataset's events.csv (automatic masks) against the truth."""
    events = out / "store" / "events.csv"
    if not events.exists():
        return []
    truth_dir = out / "dataset" / "truth"
    lines = ["", "## Through fbd-build-dataset (automatic masks)", "",
             "The builder's own masks (no truth), one event per sequence: the detection",
             "nearest the contact time estimated from the sound. Error against the",
             "nearest true contact of any body.", "",
             "| fps | events | within a frame period of a contact | median abs error (ms) | p90 abs error (ms) |",
             "|---|---|---|---|---|"]
    by_fps = {}
    for r in csv.DictReader(open(events)):
        contacts = json.load(open(truth_dir / f"{r['clip_id']}.json"))["events"]
        err = min((float(r["t_video_s"]) - c["t_contact_s"] for c in contacts), key=abs)
        by_fps.setdefault(int(r["fps"]), []).append(abs(err) * 1e3)
    for fps in sorted(by_fps, reverse=True):
        errs = by_fps[fps]
        near = sorted(e for e in errs if e < 1000 / fps)
        p90 = near[int(0.9 * (len(near) - 1))] if near else float("nan")
        lines.append(f"| {fps} | {len(errs)} | {len(near)} | {median(near):.3f} | {p90:.3f} |")
    return lines


def main(out):
    out = Path(out)
    rows = list(csv.DictReader(open(out / "errors.csv")))
    proto = list(csv.DictReader(open(out / "protocol.csv")))
    fps_list = [240, 120, 60, 30]
    lines = ["# Video event accuracy (simulated clips)", ""]
    backend = rows[0]["flow_backend"] if rows else "?"
    clips = len({r["clip"] for r in rows})
    dets = list(csv.DictReader(open(out / "detections.csv"))) if (out / "detections.csv").exists() else []
    found = [d for d in dets if d["t_video_s"]]
    track = found[0]["track"] if found else "?"
    fit = found[0]["fit"] if found else "?"
    lines.append(f"{clips} clips; each body timed on its own truth mask; track `{track}`, fit `{fit}`"
                 f" (flow backend `{backend}` where flow is used).")
    lines.append("Error = detected − true contact time; rates below 240 fps are decimated captures.")
    lines.append("Timeable: contacts with at least 3 frames of the clip on each side (k = 3).")
    lines.append("Spurious: detections farther than one frame period from every contact of their body.")
    lines.append("")
    lines.append("| fps | rolling-shutter correction | contacts | timeable | detected | median abs error (ms) | p90 abs error (ms) | spurious | frame period (ms) |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    truth = {}
    for r in rows:
        truth.setdefault((r["clip"], r["body"]), set()).add(float(r["t_true_s"]))
    for fps in fps_list:
        for rs in ("1", "0"):
            sel = [r for r in rows if int(r["fps"]) == fps and r["rs_correction"] == rs]
            if not sel:
                continue
            timeable = sum(int(r["frames_around"]) >= 3 for r in sel)
            errs = sorted(abs(float(r["error_ms"])) for r in sel if r["detected"] == "1")
            p90 = errs[int(0.9 * (len(errs) - 1))] if errs else float("nan")
            spurious = sum(1 for d in found if int(d["fps"]) == fps and d["rs_correction"] == rs
                           and min((abs(float(d["t_video_s"]) - t) for t in
                                    truth.get((d["clip"], d["body"]), {1e9})), default=1e9) >= 1 / fps)
            lines.append(f"| {fps} | {'on' if rs == '1' else 'off'} | {len(sel)} | {timeable} | {len(errs)} | "
                         f"{median(errs):.3f} | {p90:.3f} | {spurious} | {1000 / fps:.2f} |")
    lines += ["", "## By kind of contact (correction on)", "",
              "| kind | fps | contacts | detected | median abs error (ms) |", "|---|---|---|---|---|"]
    for kind in sorted({r["kind"] for r in rows}):
        for fps in fps_list:
            sel = [r for r in rows if r["kind"] == kind and int(r["fps"]) == fps and r["rs_correction"] == "1"]
            errs = [abs(float(r["error_ms"])) for r in sel if r["detected"] == "1"]
            lines.append(f"| {kind} | {fps} | {len(sel)} | {len(errs)} | {median(errs):.3f} |")
    lines += ["", "## By material and motion (240 and 30 fps, correction on)", "",
              "| group | fps | detected | median abs error (ms) |", "|---|---|---|---|"]
    for key in ("material", "motion"):
        for val in sorted({r[key] for r in rows}):
            for fps in (240, 30):
                sel = [abs(float(r["error_ms"])) for r in rows
                       if r[key] == val and int(r["fps"]) == fps and r["rs_correction"] == "1"
                       and r["detected"] == "1"]
                lines.append(f"| {key}={val} | {fps} | {len(sel)} | {median(sel):.3f} |")
    # Distance changes the object's size in the image (the simulated rig
    # zooms with distance, so the bands also differ in zoom).
    bands = [(0, 5), (5, 10), (10, 20), (20, 1e9)]
    lines += ["", "## By distance to the camera (correction on)", "",
              "| distance (m) | fps | contacts | detected | median abs error (ms) |", "|---|---|---|---|---|"]
    for lo, hi in bands:
        label = f"{lo}–{hi}" if hi < 1e9 else f"≥ {lo}"
        for fps in (240, 30):
            sel = [r for r in rows if lo <= float(r["distance_m"]) < hi and int(r["fps"]) == fps
                   and r["rs_correction"] == "1"]
            if not sel:
                continue
            errs = [abs(float(r["error_ms"])) for r in sel if r["detected"] == "1"]
            lines.append(f"| {label} | {fps} | {len(sel)} | {len(errs)} | {median(errs):.3f} |")
    lines += ["", "## Study protocol: lower rates against the 240 fps estimate", "",
              "| fps | pairs | median abs diff vs 240 (ms) | improvement ratio (frame / diff) | study (ms) |",
              "|---|---|---|---|---|"]
    study = {30: 2.3, 60: 0.65, 120: 0.5}
    for fps in (120, 60, 30):
        d = [abs(float(r["diff_ms"])) for r in proto if int(r["fps"]) == fps]
        m = median(d)
        ratio = (1000 / fps) / m if d and m > 0 else float("nan")
        lines.append(f"| {fps} | {len(d)} | {m:.3f} | {ratio:.1f} | {study[fps]} |")
    lines += builder_section(out)
    (out / "summary.md").write_text("\n".join(lines) + "\n")

    fig, ax = plt.subplots(figsize=(6, 4))
    data = [[abs(float(r["error_ms"])) for r in rows if int(r["fps"]) == f
             and r["rs_correction"] == "1" and r["detected"] == "1"] for f in fps_list]
    ax.boxplot([d if d else [float("nan")] for d in data], labels=[str(f) for f in fps_list],
               showfliers=True)
    ax.set_yscale("log")
    ax.set_xlabel("frame rate (fps)")
    ax.set_ylabel("|detected − true contact| (ms)")
    ax.set_title(f"Video event error per frame rate (simulated; {track}, {fit})")
    ax.axhline(0.25, ls="--", lw=0.8, color="g")
    ax.axhline(1.0, ls=":", lw=0.8, color="r")
    fig.tight_layout()
    fig.savefig(out / "error_per_fps.png", dpi=120)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/video-events")
