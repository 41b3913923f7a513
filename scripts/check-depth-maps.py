#!/usr/bin/python3
"""Checks a store's LiDAR depth maps against its objects' distances.

Usage: check-depth-maps.py STORE.h5 [--split test]

For each sequence with a depth_map, reads the LiDAR depth (camera z) on the
band of surface just under the object's mask at the collision frame (as wide
as the object, half its height) and prints the median, 10th and 90th
percentile of its ratio to the sequence's distance_m. A falling object lands
on that surface, so the ratio sits a little below 1 (z is shorter than the
range off the axis) when the map and the frame line up; far from 1 it says
the projected map and the frame disagree, or the object is not on a surface
at that frame.
"""
import argparse
import sys

import h5py
import numpy as np
from PIL import Image


def text(v):
    """A string attribute: the store writes fixed-length strings (bytes)."""
    return v.decode() if isinstance(v, bytes) else str(v)


def object_mask(g, h, w):
    k = w / g.attrs["source_width"]
    x, y, bw, bh = [int(v) for v in text(g.attrs["crop_box"]).split(",")]
    crop = g["mask_crop"][int(g.attrs["frame_full_index"])]
    X, Y = round(x * k), round(y * k)
    W, H = max(1, round(bw * k)), max(1, round(bh * k))
    sub = np.array(Image.fromarray(crop * 255).resize((W, H), Image.NEAREST)) > 0
    m = np.zeros((h, w), bool)
    y0, x0 = max(0, Y), max(0, X)
    y1, x1 = min(h, Y + H), min(w, X + W)
    if y1 > y0 and x1 > x0:
        m[y0:y1, x0:x1] = sub[y0 - Y:y1 - Y, x0 - X:x1 - X]
    return m


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("store")
    p.add_argument("--split", default="test", help="train, test or all")
    a = p.parse_args(argv)
    try:
        f = h5py.File(a.store, "r")
    except OSError as e:
        print(f"error: {a.store}: {e}", file=sys.stderr)
        return 2
    ratios = []
    for raw in f["/index/sequences"][:]:
        sid = text(raw)
        g = f["/sequences/" + sid]
        split = text(g.attrs["split"])
        if a.split != "all" and split != a.split:
            continue
        if "depth_map" not in g or "mask_crop" not in g:
            continue
        d = g["depth_map"][:]
        m = object_mask(g, *d.shape)
        if not m.any():
            continue
        ys, xs = np.nonzero(m)
        band = np.zeros_like(m)
        band[ys.max() + 1:ys.max() + 1 + max(2, (ys.max() - ys.min() + 1) // 2),
             xs.min():xs.max() + 1] = True
        v = d[band & (d > 0)]
        if len(v):
            ratios.append(float(np.median(v)) / float(g.attrs["distance_m"]))
    if not ratios:
        print("check-depth-maps: no sequence with a depth map and an object mask")
        return 0
    q = np.percentile(ratios, [10, 50, 90])
    print(f"check-depth-maps: {len(ratios)} {a.split} sequences: LiDAR z under the object / "
          f"distance: median {q[1]:.2f} (p10 {q[0]:.2f}, p90 {q[2]:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
