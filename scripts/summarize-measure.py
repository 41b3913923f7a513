#!/usr/bin/python3
"""Tables for scripts/measure-accuracy.sh: fbd-measure's JSON per clip against
each clip's truth (docs/formats.md), per source, frame rate and method.

  summarize-measure.py RESULTS_DIR [MODELS] > summary.md

An event is matched to the truth event heard nearest its sound (physics) or
seen nearest its contact (learned, which has no audio time of its own)."""
import glob
import json
import os
import sys

import numpy as np


def truth_events(truth):
    return [e for e in truth["events"] if e.get("audible", True)]


def match(event, truth):
    events = truth_events(truth)
    if not events:
        return None
    if event.get("t_audio_s") is not None:
        return min(events, key=lambda e: abs(e["t_audio_arrival_s"] - event["t_audio_s"]))
    return min(events, key=lambda e: abs(e["t_contact_s"] - event["t_video_s"]))


def rows_of(folder, set_name):
    rows, audible, clips = [], 0, 0
    for path in sorted(glob.glob(os.path.join(folder, set_name + "-json", "*.json"))):
        clip_id = os.path.splitext(os.path.basename(path))[0]
        truth = json.load(open(os.path.join(folder, set_name, "truth", clip_id + ".json")))
        m = json.load(open(path))
        clips += 1
        audible += len(truth_events(truth))
        fps = round(truth["camera"]["fps"])
        for e in m["events"]:
            t = match(e, truth)
            if t is None or e.get("depth_m") is None:
                continue
            err = e["depth_m"] - t["distance_m"]
            rows.append(dict(clip=clip_id, fps=fps, method=e["method"], index=e["index"],
                             depth_m=e["depth_m"], distance_m=t["distance_m"], err_m=err,
                             uncertainty_m=e["uncertainty_m"],
                             t_video_err_ms=1e3 * (e["t_video_s"] - t["t_contact_s"]),
                             t_audio_err_ms=(1e3 * (e["t_audio_s"] - t["t_audio_arrival_s"])
                                             if e.get("t_audio_s") is not None else None)))
    return rows, audible, clips


def write_csv(path, rows):
    keys = ["clip", "fps", "method", "index", "depth_m", "distance_m", "err_m", "uncertainty_m",
            "t_video_err_ms", "t_audio_err_ms"]
    with open(path, "w") as f:
        f.write(",".join(keys) + "\n")
        for r in rows:
            f.write(",".join("" if r[k] is None else (f"{r[k]:.6g}" if isinstance(r[k], float) else str(r[k]))
                             for k in keys) + "\n")


def table(rows, audible_by_fps, clips_by_fps):
    out = ["| fps | method | clips | impacts heard | measured | median AbsErr (m) | p25–p75 (m) "
           "| median AbsRel | within 5 % | median bias (m) | median |audio err| (ms) |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for fps in sorted({r["fps"] for r in rows} | set(audible_by_fps), reverse=True):
        for method in sorted({r["method"] for r in rows if r["fps"] == fps}) or ["physics"]:
            sel = [r for r in rows if r["fps"] == fps and r["method"] == method]
            if not sel:
                out.append(f"| {fps} | {method} | {clips_by_fps.get(fps, 0)} | {audible_by_fps.get(fps, 0)} "
                           "| 0 | — | — | — | — | — | — |")
                continue
            ae = np.abs([r["err_m"] for r in sel])
            rel = ae / np.array([r["distance_m"] for r in sel])
            audio = [abs(r["t_audio_err_ms"]) for r in sel if r["t_audio_err_ms"] is not None]
            out.append(
                f"| {fps} | {method} | {clips_by_fps.get(fps, 0)} | {audible_by_fps.get(fps, 0)} | {len(sel)} "
                f"| {np.median(ae):.2f} | {np.percentile(ae, 25):.2f}–{np.percentile(ae, 75):.2f} "
                f"| {100 * np.median(rel):.1f} % | {100 * np.mean(rel < 0.05):.0f} % "
                f"| {np.median([r['err_m'] for r in sel]):+.2f} "
                f"| {np.median(audio):.2f} |" if audio else
                f"| {fps} | {method} | {clips_by_fps.get(fps, 0)} | {audible_by_fps.get(fps, 0)} | {len(sel)} "
                f"| {np.median(ae):.2f} | {np.percentile(ae, 25):.2f}–{np.percentile(ae, 75):.2f} "
                f"| {100 * np.median(rel):.1f} % | {100 * np.mean(rel < 0.05):.0f} % "
                f"| {np.median([r['err_m'] for r in sel]):+.2f} | — |")
    return out


def per_fps_counts(folder, set_name):
    audible, clips = {}, {}
    for path in sorted(glob.glob(os.path.join(folder, set_name, "truth", "*.json"))):
        if path.endswith("_mask.h5"):
            continue
        t = json.load(open(path))
        fps = round(t["camera"]["fps"])
        clips[fps] = clips.get(fps, 0) + 1
        audible[fps] = audible.get(fps, 0) + len(truth_events(t))
    return audible, clips


def calibration(folder):
    rig = open(os.path.join(folder, "calibration-rig.toml")).read()
    est = spread = None
    for line in rig.splitlines():
        key, _, value = line.partition("=")
        if key.strip() == "av_offset_s":
            est = float(value)
        if key.strip() == "av_offset_spread_s":
            spread = float(value)
    true = [json.load(open(p))["sound"]["av_offset_s"]
            for p in glob.glob(os.path.join(folder, "calibration", "truth", "*.json"))]
    return est, spread, float(np.mean(true)) if true else None, len(true)


def main():
    folder = sys.argv[1]
    models = sys.argv[2] if len(sys.argv) > 2 and sys.argv[2] else None
    print("# fbd-measure accuracy (scripts/measure-accuracy.sh)\n")
    print("Simulated and independently generated clips with known truth; nothing at "
          "inference knows a distance. " + ("Learned method: models of `" + models + "`."
                                           if models else "No trained models given: physics only."))
    est, spread, true, n = calibration(folder)
    print("\n## Calibration (simulated, 10 m)\n")
    print(f"`fbd-measure calibrate` on {n} clips at a known 10 m: offset {1e3 * est:.3f} ms "
          f"(spread {1e3 * spread:.3f} ms); the device's true mean offset {1e3 * true:.3f} ms, "
          f"so the estimate is {1e3 * (est - true):+.3f} ms off it. The difference is what the "
          "contact timing and the onset add on top of the device, which calibration keeps on "
          "purpose: measuring with the same rig removes it again.")
    for set_name, title in [("simulated-240", "Simulated (fbd-simulate tiny profile, unseen seed), 240 fps, calibrated rig"),
                            ("simulated-30", "Simulated (fbd-simulate tiny profile, unseen seed), 30 fps, calibrated rig"),
                            ("independent", "Independent generator (tests/independent/make_clips.py), its rig, no offset")]:
        rows, _, _ = rows_of(folder, set_name)
        audible, clips = per_fps_counts(folder, set_name)
        write_csv(os.path.join(folder, set_name + ".csv"), rows)
        print(f"\n## {title}\n")
        print("\n".join(table(rows, audible, clips)))
    print("\n\"impacts heard\" counts the truth's audible contacts; \"measured\" the events with a "
          "depth. Per-event rows: `<set>.csv` beside this file.")


if __name__ == "__main__":
    main()
