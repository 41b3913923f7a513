#!/usr/bin/python3
"""Draws docs/simulator.md's figures from datasets made by simulator-figures.sh.

Usage: plot-simulator-figures.py WORK_DIR OUT_DIR
Frames and audio are decoded with the ffmpeg command-line tool, so the figures
show exactly what any other program reading the clips sees.
"""
import json
import os
import subprocess
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.patches
import matplotlib.pyplot as plt
import numpy as np

MATERIALS = ["wood", "metal", "foam", "rubber", "plastic", "paper"]


def truth_of(dataset):
    clip = sorted(f for f in os.listdir(os.path.join(dataset, "truth")) if f.endswith(".json"))[0]
    return json.load(open(os.path.join(dataset, "truth", clip)))


def audio_of(video):
    raw = subprocess.run(["ffmpeg", "-v", "error", "-i", video, "-f", "f32le", "-ac", "1", "-ar", "48000", "-"],
                         check=True, capture_output=True).stdout
    return np.frombuffer(raw, dtype=np.float32)


def frame_at(video, t):
    w_h = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0", "-show_entries",
                          "stream=width,height", "-of", "csv=p=0", video],
                         check=True, capture_output=True, text=True).stdout.strip().split(",")
    w, h = int(w_h[0]), int(w_h[1])
    raw = subprocess.run(["ffmpeg", "-v", "error", "-ss", f"{t:.6f}", "-i", video, "-frames:v", "1",
                          "-f", "rawvideo", "-pix_fmt", "rgb24", "-"], check=True, capture_output=True).stdout
    return np.frombuffer(raw, dtype=np.uint8).reshape(h, w, 3)


def main():
    work, out = sys.argv[1], sys.argv[2]
    # Waveforms: 60 ms around the first arrival of each material's impact.
    fig, axes = plt.subplots(len(MATERIALS), 1, figsize=(7, 9), sharex=True)
    for ax, m in zip(axes, MATERIALS):
        d = os.path.join(work, m)
        t = truth_of(d)
        ev = next(e for e in t["events"] if e["audible"])
        x = audio_of(os.path.join(d, t["manifest"]["video"]))
        i0 = int(round(ev["t_audio_arrival_s"] * 48000))
        seg = x[max(0, i0 - 480):i0 + 2400]
        ms = (np.arange(len(seg)) + max(0, i0 - 480) - i0) / 48.0
        ax.plot(ms, seg, lw=0.6, color="#335")
        ax.axvline(0, color="#c33", lw=0.8)
        ax.set_ylabel(m)
        ax.set_title(f"{t['manifest']['object']}, {t['distance_m']:.1f} m, impact {ev['impact_speed_mps']:.1f} m/s",
                     fontsize=8, loc="right")
    axes[-1].set_xlabel("time from the true sound arrival (ms); red line = arrival")
    fig.suptitle("Simulated recordings (fbd-simulate), one impact per material", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sim-waveforms.png"), dpi=90)

    # Frames: the whole view at the first contact (box = the object), then
    # close-ups two frames before, at and two frames after the contact.
    scenes = [os.path.join(work, m) for m in ["wood", "rubber", "metal"]] + [os.path.join(work, "human")]
    fig, axes = plt.subplots(len(scenes), 4, figsize=(12, 1.9 * len(scenes)),
                             gridspec_kw={"width_ratios": [1.6, 1, 1, 1]})
    for row, d in zip(axes, scenes):
        t = truth_of(d)
        ev = t["events"][0]
        video = os.path.join(d, t["manifest"]["video"])
        track = t["track"]
        k = min(range(len(track)), key=lambda i: abs(track[i]["t_s"] - ev["t_contact_s"]))
        x, y, w, h = track[k]["bbox"]
        full = frame_at(video, track[k]["t_s"])
        row[0].imshow(full)
        row[0].add_patch(matplotlib.patches.Rectangle((x - 4, y - 4), w + 8, h + 8, fill=False, color="red", lw=1))
        row[0].set_title(f"{t['manifest']['object']} · {t['manifest']['environment']} · "
                         f"{t['distance_m']:.1f} m · zoom {t['camera']['zoom']:g}", fontsize=7)
        cx, cy = x + w // 2, y + h // 2
        half = max(24, int(1.5 * max(w, h)))
        for ax, dk, label in zip(row[1:], [-2, 0, 2], ["2 frames before", "contact frame", "2 frames after"]):
            kk = min(max(k + dk, 0), len(track) - 1)
            img = frame_at(video, track[kk]["t_s"])
            y0, y1 = max(0, cy - half), min(img.shape[0], cy + half)
            x0, x1 = max(0, cx - half), min(img.shape[1], cx + half)
            ax.imshow(img[y0:y1, x0:x1], interpolation="nearest")
            ax.set_title(f"{label} (t = {1e3 * track[kk]['t_s']:.1f} ms)", fontsize=7)
        for ax in row:
            ax.set_xticks([])
            ax.set_yticks([])
    fig.suptitle("Simulated frames (fbd-simulate, 1280x720, 240 fps); true contact "
                 "times lie between frames", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sim-frames.png"), dpi=80)


if __name__ == "__main__":
    main()
