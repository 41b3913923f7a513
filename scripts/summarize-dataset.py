#!/usr/bin/python3
"""Summarizes a dataset folder (manifest.csv + truth/*.json when present).

Usage: summarize-dataset.py DATASET_DIR OUT_DIR

Writes OUT_DIR/dataset.csv (one row per clip), OUT_DIR/dataset.md (counts per
material, motion, environment and distance band) and OUT_DIR/distances.png.
Datasets made by fbd-simulate are labelled as simulated.
"""
import csv
import json
import os
import sys
from collections import Counter

BANDS = [(0, 5), (5, 10), (10, 20), (20, 35), (35, 65)]


def band(d):
    for lo, hi in BANDS:
        if lo <= d < hi:
            return f"{lo}-{hi} m"
    return "other"


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    data, out = sys.argv[1], sys.argv[2]
    manifest = os.path.join(data, "manifest.csv")
    if not os.path.exists(manifest):
        sys.exit(f"error: {manifest}: no such file")
    with open(manifest, newline="") as f:
        rows = list(csv.DictReader(f))
    simulated = os.path.exists(os.path.join(data, "simulate.toml"))
    clips = []
    for r in rows:
        truth_path = os.path.join(data, "truth", r["clip_id"] + ".json")
        truth = json.load(open(truth_path)) if os.path.exists(truth_path) else None
        distance = float(r["distance_m"]) if r.get("distance_m") else (truth or {}).get("distance_m")
        events = [e for e in (truth or {}).get("events", []) if e.get("audible")]
        clips.append({
            "clip_id": r["clip_id"], "object": r.get("object", ""), "material": r.get("material", ""),
            "motion": r.get("motion", ""), "environment": r.get("environment", ""),
            "distance_m": distance, "audible_events": len(events),
            "bodies": len({e["body"] for e in events}) if events else "",
            "av_offset_ms": round(1e3 * truth["sound"]["av_offset_s"], 3) if truth else "",
            "flight_time_ms": round(1e3 * distance / truth["sound"]["speed_of_sound_mps"], 3)
            if truth and distance else "",
        })
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "dataset.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(clips[0].keys()) if clips else ["clip_id"])
        w.writeheader()
        w.writerows(clips)

    kind = "simulated (fbd-simulate)" if simulated else "recorded"
    lines = [f"# Dataset summary: {os.path.basename(os.path.normpath(data))}", "",
             f"{len(clips)} clips, {kind}. Made by scripts/summarize-dataset.py.", ""]
    for key in ["material", "motion", "environment"]:
        counts = Counter(c[key] for c in clips)
        lines += [f"| {key} | clips |", "|---|---|"] + [f"| {k} | {v} |" for k, v in sorted(counts.items())] + [""]
    counts = Counter(band(c["distance_m"]) for c in clips if c["distance_m"] is not None)
    lines += ["| distance | clips |", "|---|---|"]
    lines += [f"| {f'{lo}-{hi} m'} | {counts.get(f'{lo}-{hi} m', 0)} |" for lo, hi in BANDS] + [""]
    multi = sum(1 for c in clips if isinstance(c["bodies"], int) and c["bodies"] > 1)
    lines += [f"Clips with more than one sounding body: {multi}.", ""]
    with open(os.path.join(out, "dataset.md"), "w") as f:
        f.write("\n".join(lines))

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        d = [c["distance_m"] for c in clips if c["distance_m"] is not None]
        fig, ax = plt.subplots(figsize=(5, 3))
        ax.hist(d, bins=20, color="#4477aa")
        ax.set_xlabel("distance (m)")
        ax.set_ylabel("clips")
        ax.set_title(f"{len(d)} clips, {kind}")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "distances.png"), dpi=100)
    except ImportError:
        print("summarize-dataset: matplotlib missing, no plot written", file=sys.stderr)


if __name__ == "__main__":
    main()
