#!/usr/bin/env python3
"""Independent test clips for FBDepth's video contact-timing stage.

Renders small objects hitting the ground as a phone films them (pinhole
camera, rolling shutter, exposure blur, sensor noise, handheld shake, H.264)
with impact sounds delayed by distance / speed of sound, in the dataset
layout of docs/formats.md. It deliberately shares no code, parameters or
look with fbd-simulate: a stage tuned on that simulator is measured here on
video it has never seen. Only numpy, h5py and the ffmpeg command line.
"""
import argparse
import ctypes
import json
import os
import subprocess
import sys
import tempfile
import time
import wave

import h5py
import numpy as np

G = 9.81
SR = 48000
TEMP_C = 20.0
SOUND_MPS = 331.3 * np.sqrt(1.0 + TEMP_C / 273.15)
SCENARIOS = ("drop", "block", "hammer", "spin")
AUDIBLE_MPS = 0.25   # slower touches make no sound
REST_MPS = 0.08      # a rebound slower than this is taken as coming to rest
TAU = 2 * np.pi


class GenError(Exception):
    pass


# ---------------------------------------------------------------- motion
class Path:
    """Piecewise constant-acceleration motion in metres (camera frame, y down).

    Every piece is a quadratic in time, so contacts are solved in closed form
    and are exact, never snapped to frames or integration steps."""

    def __init__(self, p, v=(0, 0), a=(0, 0)):
        self.t, self.p, self.v, self.a = [0.0], [np.array(p, float)], [np.array(v, float)], [np.array(a, float)]
        self.arr = None

    def eval(self, t):
        if self.arr is None:
            self.arr = [np.array(q) for q in (self.t, self.p, self.v, self.a)]
        ts, ps, vs, accs = self.arr
        t = np.asarray(t, float)
        i = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 1)
        tau = (t - ts[i])[..., None]
        p, v, a = ps[i], vs[i], accs[i]
        return p + v * tau + 0.5 * a * tau * tau, v + a * tau

    def then(self, t, v, a=(0, 0), y=None):
        """New piece from t; y pins the height to the exactly known contact height."""
        p = self.eval(t)[0].copy()
        if y is not None:
            p[1] = y
        self.t.append(float(t)), self.p.append(p), self.v.append(np.array(v, float)), self.a.append(np.array(a, float))
        self.arr = None


class Wander:
    """Smooth aimless motion (a sum of slow sinusoids) for a silent distractor."""

    def __init__(self, rng, centre, speed):
        self.c = np.array(centre, float)
        self.f = rng.uniform(0.6, 2.2, (2, 2))
        self.amp = speed / (TAU * self.f) * rng.uniform(0.4, 1.0, (2, 2))
        self.ph = rng.uniform(0, TAU, (2, 2))

    def eval(self, t):
        w = TAU * self.f * np.asarray(t, float)[..., None, None] + self.ph
        return self.c + (self.amp * np.sin(w)).sum(-1), (self.amp * TAU * self.f * np.cos(w)).sum(-1)


class Spin:
    """Piecewise constant angular velocity (rad/s, clockwise on screen)."""

    def __init__(self, theta, omega):
        self.t, self.th, self.w = [0.0], [theta], [omega]

    def eval(self, t):
        t = np.asarray(t, float)
        i = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 1)
        return np.asarray(self.th)[i] + np.asarray(self.w)[i] * (t - np.asarray(self.t)[i])

    def then(self, t, omega):
        self.th.append(float(self.eval(t))), self.t.append(float(t)), self.w.append(float(omega))


# ---------------------------------------------------------------- shapes (local pixel coordinates)
def ellipse(x, y, cx, cy, a, b, rot=0.0):
    ex, ey = x - cx, y - cy
    if rot:
        ex, ey = np.cos(rot) * ex + np.sin(rot) * ey, -np.sin(rot) * ex + np.cos(rot) * ey
    return (ex / a) ** 2 + (ey / b) ** 2 <= 1.0


def rect(x, y, cx, cy, hw, hh, rot=0.0):
    ex, ey = x - cx, y - cy
    if rot:
        ex, ey = np.cos(rot) * ex + np.sin(rot) * ey, -np.sin(rot) * ex + np.cos(rot) * ey
    return (np.abs(ex) <= hw) & (np.abs(ey) <= hh)


def capsule(x, y, x0, y0, x1, y1, rad):
    vx, vy = x1 - x0, y1 - y0
    h = np.clip(((x - x0) * vx + (y - y0) * vy) / (vx * vx + vy * vy), 0, 1)
    return (x - x0 - h * vx) ** 2 + (y - y0 - h * vy) ** 2 <= rad * rad


def paint(shape, layers):
    """Colour of the first layer (mask, rgb) that covers each sample."""
    rgb = np.zeros(shape + (3,), np.float32)
    for m, c in reversed(layers):
        rgb = np.where(m[..., None], c, rgb)
    return rgb


def strong_colour(rng):
    h, s, v = rng.uniform(0, 1), rng.uniform(0.7, 1.0), rng.uniform(0.65, 1.0)
    k = (np.array([5, 3, 1]) + h * 6) % 6
    return (v - v * s * np.clip(np.minimum(k, 4 - k), 0, 1)).astype(np.float32)


SKIN = np.array([[0.95, 0.78, 0.66], [0.86, 0.65, 0.50], [0.70, 0.50, 0.36], [0.52, 0.36, 0.25], [0.35, 0.23, 0.16]])


class Ball:
    def __init__(self, rng, r, pattern=None):
        self.r, self.box = r, (-r, -r, r, r)
        self.light = np.array([rng.uniform(-0.6, 0.6), -rng.uniform(0.3, 0.8), 0.7])
        self.light /= np.linalg.norm(self.light)
        self.pattern, self.gloss = pattern, rng.uniform(0.0, 0.35)
        self.pal = np.array([strong_colour(rng) for _ in range(3)] + [rng.uniform(0.85, 1.0, 3)], np.float32)
        self.nseg = int(rng.choice([4, 6, 8]))
        self.spots = rng.uniform(0, TAU, 4), rng.uniform(0.25, 0.7, 4)

    def sample(self, x, y, ang):
        r = self.r
        q = (x * x + y * y) / (r * r)
        lam = np.clip((x * self.light[0] + y * self.light[1]) / r + np.sqrt(np.clip(1 - q, 0, 1)) * self.light[2], 0, 1)
        if self.pattern == "segments":   # beach ball: coloured sectors turning with the ball
            odd = (np.floor((np.arctan2(y, x) - ang) * self.nseg / TAU).astype(int) % 2 == 1)[..., None]
            rgb = np.where(odd, self.pal[3], self.pal[0])
        elif self.pattern == "spots":
            rgb = paint(x.shape, [(np.hypot(x - rr * r * np.cos(ps + ang), y - rr * r * np.sin(ps + ang)) < 0.27 * r,
                                   self.pal[1]) for ps, rr in zip(*self.spots)] + [(q <= 1, self.pal[0])])
        else:
            rgb = np.broadcast_to(self.pal[0], x.shape + (3,))
        return q <= 1, rgb * (0.3 + 0.7 * lam)[..., None] + (self.gloss * lam ** 24)[..., None]


class Block:
    def __init__(self, rng, hw, hh, material):
        self.hw, self.hh, self.box = hw, hh, (-hw, -hh, hw, hh)
        base = {"wood": [0.72, 0.50, 0.28], "metal": [0.55, 0.58, 0.62]}.get(material)
        self.col = np.array(base, np.float32) * rng.uniform(0.8, 1.15) if base else strong_colour(rng)
        self.grain = rng.uniform(0.6, 1.6) if material == "wood" else 0.0

    def sample(self, x, y, ang):
        inside = (np.abs(x) <= self.hw) & (np.abs(y) <= self.hh)
        edge = np.minimum(self.hw - np.abs(x), self.hh - np.abs(y)) < 1.2   # bevel reads as an outline
        shade = np.where(edge, 0.7, 1.0) * (1 + 0.12 * np.sin(y * self.grain * 2.1 + 0.8 * np.sin(x * 0.3)) * (self.grain > 0))
        return inside, self.col * (shade * np.where(y < -self.hh + 2, 1.15, 1.0))[..., None]


class Hammer:
    """Dark head (striking face at the bottom) with a handle out to one side."""

    def __init__(self, rng, hw, hh):
        self.hw, self.hh = hw, hh
        self.side, self.tilt = rng.choice([-1, 1]), np.radians(rng.uniform(5, 35))
        self.len, self.th = hh * rng.uniform(2.8, 4.5), max(1.6, hh * rng.uniform(0.12, 0.2))
        self.dir = np.array([self.side * np.cos(self.tilt), -np.sin(self.tilt)])
        self.head = np.full(3, rng.uniform(0.12, 0.3), np.float32)
        self.handle = [np.array([0.75, 0.55, 0.32], np.float32), strong_colour(rng)][rng.integers(2)]
        self.hc, self.grip = self.dir * (hw + self.len / 2), self.dir * (hw + 0.85 * self.len)
        n = np.array([-self.dir[1], self.dir[0]])
        pts = [self.hc + i * self.dir * self.len / 2 + j * n * self.th for i in (-1, 1) for j in (-1, 1)]
        pts += [np.array([i * hw, j * hh]) for i in (-1, 1) for j in (-1, 1)]
        self.box = tuple(np.min(pts, 0)) + tuple(np.max(pts, 0))

    def sample(self, x, y, ang):
        head = rect(x, y, 0, 0, self.hw, self.hh)
        handle = rect(x, y, self.hc[0], self.hc[1], self.len / 2, self.th, np.arctan2(self.dir[1], self.dir[0]))
        shine = head & (np.abs(x + self.hw * 0.4) < self.hw * 0.2)
        return head | handle, paint(x.shape, [(shine, self.head * 1.9), (head, self.head), (handle, self.handle)])


class Hand:
    """Palm, thumb and an arm (sleeve) reaching in along arm_dir."""

    def __init__(self, rng, a, arm_dir):
        self.a, self.b = a, a * rng.uniform(0.65, 0.85)
        self.skin = SKIN[rng.integers(len(SKIN))] * rng.uniform(0.9, 1.08)
        self.sleeve = strong_colour(rng) * rng.uniform(0.4, 0.9)
        self.arm = np.array(arm_dir, float) / np.linalg.norm(arm_dir)
        self.thumb = -self.arm[1], self.arm[0]
        self.end = self.arm * a * rng.uniform(5, 8)
        self.box = (min(-a, self.end[0]) - a, min(-a, self.end[1]) - a, max(a, self.end[0]) + a, max(a, self.end[1]) + a)

    def sample(self, x, y, ang):
        rot = np.arctan2(self.arm[1], self.arm[0])
        palm = ellipse(x, y, 0, 0, self.a, self.b, rot)
        thumb = ellipse(x, y, self.thumb[0] * self.b * 0.9, self.thumb[1] * self.b * 0.9, self.a * 0.55, self.b * 0.35, rot)
        arm = capsule(x, y, self.arm[0] * self.a * 0.8, self.arm[1] * self.a * 0.8, *self.end, self.b * 0.85)
        return palm | thumb | arm, paint(x.shape, [(palm | thumb, self.skin), (arm, self.sleeve)])


class Foot:
    """A shoe with its sole's bottom centre at the origin, and a shin above it."""

    def __init__(self, rng, length):
        self.l, self.h = length, length * rng.uniform(0.3, 0.4)
        self.shoe, self.sole = strong_colour(rng) * rng.uniform(0.3, 1.0), np.full(3, rng.uniform(0.1, 0.9), np.float32)
        self.trouser = strong_colour(rng) * rng.uniform(0.2, 0.6)
        self.leg = length * rng.uniform(2.0, 3.0)   # a shin: the rest of the walker is out of the picture
        self.box = (-self.l / 2, -self.leg - 0.3 * self.l, self.l / 2, 0)

    def sample(self, x, y, ang):
        sole = rect(x, y, 0, -0.1 * self.h, self.l / 2, 0.1 * self.h)
        upper = ellipse(x, y, 0.05 * self.l, -0.45 * self.h, self.l / 2, 0.45 * self.h)
        leg = capsule(x, y, -0.2 * self.l, -0.7 * self.h, -0.25 * self.l, -self.leg, 0.25 * self.l)
        return sole | upper | leg, paint(x.shape, [(sole, self.sole), (upper, self.shoe), (leg, self.trouser)])


class Drawable:
    """A shape moved by a metric path, projected with pixel scale fx / Z."""

    def __init__(self, cam, path, shape, body=-1, spin=None, offset=(0, 0), half=(0.0, 0.0)):
        self.cam, self.path, self.shape, self.body, self.spin = cam, path, shape, body, spin
        self.off, (self.half_w, self.half_h) = np.array(offset, float), half   # half size in metres (shadow)

    def uv(self, t):
        p, v = self.path.eval(t)
        s = self.cam["s"]
        return self.cam["cx"] + s * p[..., 0] + self.off[0], self.cam["cy"] + s * p[..., 1] + self.off[1], s * v

    def state(self, t):
        u, v, _ = self.uv(t)
        return u, v, self.spin.eval(t) if self.spin else np.zeros_like(u)

    def speed_px(self, t):
        rim = np.abs(np.asarray(self.spin.w)).max() * self.shape.r if self.spin else 0.0
        return np.abs(self.uv(t)[2]).max() + rim


# ---------------------------------------------------------------- backgrounds
class Noise:
    """Value noise on a random 256×256 lattice; fbm sums rotated octaves so no grid shows."""

    def __init__(self, rng):
        self.g = rng.random((256, 256), dtype=np.float32)

    def __call__(self, x, y):
        x0, y0 = np.floor(x), np.floor(y)
        fx, fy = x - x0, y - y0
        fx, fy = fx * fx * (3 - 2 * fx), fy * fy * (3 - 2 * fy)
        i, j = x0.astype(np.int64) & 255, y0.astype(np.int64) & 255
        a, b, c, d = self.g[j, i], self.g[j, (i + 1) & 255], self.g[(j + 1) & 255, i], self.g[(j + 1) & 255, (i + 1) & 255]
        return a + (b - a) * fx + (c - a) * fy + (a - b - c + d) * fx * fy

    def fbm(self, x, y, octaves=4):
        tot = np.zeros(np.shape(x), np.float32)
        for o in range(octaves):
            ca, sa = np.cos(0.9 * o + 0.4), np.sin(0.9 * o + 0.4)
            tot += 0.5 ** o * self((x * ca - y * sa) * 2 ** o + 37.1 * o, (x * sa + y * ca) * 2 ** o + 11.7 * o)
        return tot / (2 - 0.5 ** (octaves - 1))

    def cell(self, i, j):
        return self.g[j.astype(np.int64) & 255, (i.astype(np.int64) * 7 + 3) & 255]


def hsv_jitter(rng, rgb, amount=0.15):
    return np.clip(np.array(rgb, np.float32) * rng.uniform(1 - amount, 1 + amount, 3), 0, 1)


def grid_texture(nz, p, q, w, h, joint, stagger, base, joint_col, jitter):
    """Bricks, tiles, pavers, planks: cells of w×h metres with joints and per-cell shade."""
    row = np.floor(q / h)
    pp = p + stagger * w * (row % 2)
    col = np.floor(pp / w)
    fu, fv = pp - col * w, q - row * h
    in_joint = (np.minimum(fu, w - fu) < joint / 2) | (np.minimum(fv, h - fv) < joint / 2)
    cell = (1 - jitter) + 2 * jitter * nz.cell(col, row)
    return np.where(in_joint[..., None], joint_col, base * cell[..., None])


def make_background(rng, cam, geo, W, H, M, board):
    """Wall behind the contact and a ground plane in perspective, rendered once per clip.

    Coordinates are metric (wall: x,y at depth Z_w; ground: x,z at height Yg), with
    feature sizes drawn in pixels at the contact depth so every distance stays textured."""
    nz = Noise(rng)
    fx, cx, cy, s = cam["fx"], cam["cx"], cam["cy"], cam["s"]
    s_w, v_w, Yg = fx / geo["Z_w"], geo["v_w"], geo["Yg"]
    wall_kind = rng.choice(["brick", "tiles", "plaster", "planks", "hedge"])
    ground_kind = rng.choice(["asphalt", "grass", "pavers", "floorboards", "gravel"])
    wall_base = {"brick": [0.62, 0.30, 0.22], "tiles": rng.uniform(0.5, 0.95, 3), "plaster": rng.uniform(0.45, 0.9, 3),
                 "planks": [0.55, 0.40, 0.26], "hedge": [0.18, 0.38, 0.14]}[wall_kind]
    ground_base = {"asphalt": [0.33, 0.33, 0.35], "grass": [0.25, 0.45, 0.16], "pavers": rng.uniform(0.35, 0.7, 3),
                   "floorboards": [0.62, 0.45, 0.30], "gravel": [0.58, 0.53, 0.45]}[ground_kind]
    wall_base, ground_base = hsv_jitter(rng, wall_base, 0.25), hsv_jitter(rng, ground_base, 0.25)
    joint_col = hsv_jitter(rng, [0.7, 0.68, 0.64], 0.2)
    cw, ch, cj = rng.uniform(16, 50), rng.uniform(0.3, 0.5), rng.uniform(1.0, 2.5)   # cell size in px
    gw, gh = rng.uniform(18, 60), rng.uniform(0.4, 1.0)
    fine, grain = rng.uniform(0.1, 0.35), rng.uniform(1.0, 3.0)
    light = rng.uniform(0.15, 0.4)
    skirting = hsv_jitter(rng, [0.85, 0.85, 0.82], 0.3) if rng.random() < 0.35 else None
    sk_h = rng.uniform(2, 6)

    def wall(x, y):
        p, q = (x - cx) / s_w, (y - cy) / s_w
        u = 1.0 / s_w
        speck = nz.fbm(p / (grain * u), q / (grain * u), 3)[..., None]
        blot = nz.fbm(p / (70 * u) + 50, q / (70 * u), 3)[..., None]
        if wall_kind == "brick":
            rgb = grid_texture(nz, p, q, cw * u, cw * ch * u, cj * u, 0.5, wall_base, joint_col, 0.18)
        elif wall_kind == "tiles":
            rgb = grid_texture(nz, p, q, cw * u, cw * u, cj * u, 0.0, wall_base, joint_col, 0.05)
        elif wall_kind == "planks":
            rgb = grid_texture(nz, p, np.full_like(p, 0.5), cw * 0.5 * u, 1.0, cj * u, 0.0, wall_base, wall_base * 0.3, 0.15)
            rgb = rgb * (0.85 + 0.3 * nz(p / (3 * u), q / (40 * u)))[..., None]
        elif wall_kind == "hedge":
            rgb = wall_base * (0.35 + 1.3 * nz.fbm(p / (1.3 * u), q / (1.3 * u), 2))[..., None]
        else:
            rgb = np.broadcast_to(wall_base, p.shape + (3,))
        return rgb * (1 - fine + 2 * fine * speck) * (0.8 + 0.4 * blot)

    def ground(x, y):
        zg = fx * Yg / np.maximum(y - cy, 1e-3)          # depth of the ground seen in this row
        p, q = (x - cx) * zg / fx, zg
        u = 1.0 / s
        speck = nz.fbm(p / (grain * u) + 99, q / (grain * u), 3)[..., None]
        blot = nz.fbm(p / (90 * u), q / (90 * u) + 7, 3)[..., None]
        if ground_kind == "pavers":
            rgb = grid_texture(nz, p, q, gw * u, gw * gh * u, cj * u, 0.5, ground_base, joint_col * 0.7, 0.15)
        elif ground_kind == "floorboards":
            rgb = grid_texture(nz, q, p, gw * 4 * u, gw * 0.4 * u, 0.8 * u, 0.37, ground_base, ground_base * 0.4, 0.12)
        elif ground_kind == "grass":
            blades = nz(p / (0.8 * u), q / (4 * u))[..., None]
            rgb = ground_base * (0.3 + 1.4 * blades) * (0.6 + 0.8 * speck)
        elif ground_kind == "gravel":
            stones = nz(p / (1.5 * u), q / (1.5 * u))[..., None]
            rgb = ground_base * (0.5 + 1.0 * stones) ** 1.5
        else:
            rgb = ground_base * (0.6 + 0.8 * nz(p / (0.9 * u), q / (0.9 * u)))[..., None]
        rgb = rgb * (1 - fine + 2 * fine * speck) * (0.75 + 0.5 * blot)
        return rgb * (1 - 0.35 * np.exp(-(y - v_w) / 3.0))[..., None]   # contact shadow at the wall's foot

    ys, xs = np.mgrid[-M:H + M, -M:W + M].astype(np.float32)
    acc = np.zeros(xs.shape + (3,), np.float32)
    for oy, ox in ((-0.25, -0.25), (-0.25, 0.25), (0.25, -0.25), (0.25, 0.25)):   # 2×2 supersampling
        x, y = xs + ox, ys + oy
        is_wall = y < v_w
        img = np.empty(x.shape + (3,), np.float32)
        img[is_wall] = wall(x[is_wall], y[is_wall])
        img[~is_wall] = ground(x[~is_wall], y[~is_wall])
        if skirting is not None:
            img[(y < v_w) & (y >= v_w - sk_h)] = skirting
        if board is not None:   # the struck plank: a front face and a lit top edge
            u0, u1, vt, vb, col = board
            face = (x >= u0) & (x <= u1) & (y >= vt) & (y <= vb)
            img[face] = col * (0.8 + 0.3 * nz(x[face] / 6.0, y[face] / 0.7))[..., None] * np.where(y[face] < vt + 1, 1.3, 1.0)[..., None]
        acc += img
    acc /= 4
    r2 = ((xs - cx) ** 2 + (ys - cy) ** 2) / (cx * cx + cy * cy)
    acc *= ((1 - rng.uniform(0, 0.35) * r2) * (1 - light + 2 * light * nz.fbm(xs / 400 + 3, ys / 400, 2)))[..., None]
    return np.clip(acc, 0, 1), f"{wall_kind}_wall_{ground_kind}"


# ---------------------------------------------------------------- scenarios
def bounce_on(rng, path, t, y_rest, e, t_end, spin=None, r=1.0, friction=1.0):
    """Rebounds from the touch at t (restitution e) until rest or past t_end; returns the touches."""
    touches = []
    while t <= t_end:
        p, v = path.eval(t)
        v_out = float(np.clip(e + rng.normal(0, 0.03), 0.1, 0.92)) * v[1]
        vx = v[0] * friction
        if v_out < REST_MPS:   # too slow to leave the ground: it stays (a rolling ball rolls on, slowing)
            touches.append((t, v[1], "settle", p[0]))
            t_stop = abs(vx) / 0.6
            path.then(t, (vx, 0), (-np.sign(vx) * 0.6, 0), y=y_rest)
            path.then(t + t_stop, (0, 0), y=y_rest)
            if spin:
                spin.then(t, vx / r), spin.then(t + t_stop, 0.0)
            break
        touches.append((t, v[1], "bounce", p[0]))
        path.then(t, (vx, -v_out), (0, G), y=y_rest)
        if spin:   # friction at the touch pulls the spin towards rolling
            spin.then(t, 0.6 * spin.w[-1] + 0.4 * vx / r)
        t += 2 * v_out / G
    return touches


def scen_drop(rng, cam, geo, parts):
    s, D = cam["s"], geo["D"]
    r_px = rng.uniform(5, 20)
    r = r_px / s
    t_hold = rng.uniform(0.05, 0.2)
    h_max = (geo["v_g"] - 2 * r_px - 8) / s   # the release point stays in the frame
    tf = rng.uniform(0.4, 1.0) * min(np.sqrt(2 * h_max / G), 0.5 * D - t_hold)   # room left for bounces
    y_rest = geo["Yg"] - r
    path = Path((geo["X_c"], y_rest - 0.5 * G * tf * tf))
    path.then(t_hold, (0, 0), (0, G))   # released: free fall, first touch exactly at t_hold + tf
    material = str(rng.choice(["rubber", "plastic"]))
    ball = Drawable(cam, path, Ball(rng, r_px), body=0, half=(r, r))
    if rng.random() < 0.6:   # the hand that held it rises away after letting go
        hp = Path((geo["X_c"] + rng.uniform(-0.3, 0.3) * r, y_rest - 0.5 * G * tf * tf - 1.6 * r))
        T = rng.uniform(0.2, 0.45)
        v = np.array([rng.uniform(-0.4, 0.4), -rng.uniform(0.4, 1.2)])
        hp.then(t_hold, v, -v / T), hp.then(t_hold + T, (0, 0))
        parts.append(Drawable(cam, hp, Hand(rng, r_px * rng.uniform(1.0, 1.4), (rng.uniform(-0.5, 0.5), -1))))
    parts.append(ball)
    touches = bounce_on(rng, path, t_hold + tf, y_rest, rng.uniform(0.3, 0.8), D)
    return ball, r_px, dict(object=f"{material}_ball", material=material, motion="free_fall", sound=f"synth:{material}",
                            touches=touches, y_contact=geo["Yg"])


def scen_block(rng, cam, geo, parts):
    s, D = cam["s"], geo["D"]
    hw_px = rng.uniform(6, 20)
    hh_px = rng.uniform(4, min(15, hw_px * 1.2))
    hh = hh_px / s
    for _ in range(100):   # a toss whose whole arc stays in the frame
        t_c, vy0 = rng.uniform(0.2, D - 0.25), rng.uniform(-1.0, 1.5)
        drop = vy0 * t_c + 0.5 * G * t_c * t_c
        rise = vy0 * vy0 / (2 * G) if vy0 < 0 else 0.0
        if drop > 0 and (drop + rise) * s + 2 * hh_px + 4 <= geo["v_g"]:
            break
    else:
        t_c, vy0, drop = 0.2, 0.0, 0.5 * G * 0.04
    vx = rng.uniform(-0.3, 0.3)
    y_rest = geo["Yg"] - hh
    path = Path((geo["X_c"] - vx * t_c, y_rest - drop), (vx, vy0), (0, G))
    path.then(t_c, (0, 0), y=y_rest)   # stops dead
    material = str(rng.choice(["wood", "plastic", "metal"]))
    block = Drawable(cam, path, Block(rng, hw_px, hh_px, material), body=0, half=(hw_px / s, hh))
    parts.append(block)
    return block, max(hw_px, hh_px), dict(object=f"{material}_block", material=material, motion="free_fall",
                                          sound=f"synth:{material}", touches=[(t_c, vy0 + G * t_c, "settle", geo["X_c"])],
                                          y_contact=geo["Yg"])


def scen_hammer(rng, cam, geo, parts):
    s, D = cam["s"], geo["D"]
    hh_px = rng.uniform(7, 17)   # half sizes of the head (long side vertical, face down)
    hw_px = hh_px * rng.uniform(0.35, 0.55)
    board_h, board_w = rng.uniform(3, 8), hw_px * rng.uniform(8, 14)
    v_surf = geo["v_g"] - board_h
    geo["board"] = (geo["u_c"] - board_w / 2, geo["u_c"] + board_w / 2, v_surf, geo["v_g"],
                    hsv_jitter(rng, [0.7, 0.55, 0.35], 0.2))
    y_surf = (v_surf - cam["cy"]) / s
    y_rest = y_surf - hh_px / s
    room = (v_surf - 2 * hh_px - 10) / s

    def stroke():   # a short speed-up from rest, then near-constant speed (slight pull a) into the surface
        v_c, T, a = rng.uniform(1.5, 6.0), rng.uniform(0.07, 0.18), rng.uniform(0, 3)
        tr, tb = 0.35 * T, 0.65 * T
        v0 = v_c - a * tb
        height = v0 * (0.5 * tr + tb) + 0.5 * a * tb * tb
        if height > room:
            a, v0 = 0.0, room / (0.5 * tr + tb)
            v_c, height = v0, room
        return v_c, T, a, tr, v0, height

    v_c, T, a, tr, v0, height = stroke()
    path = Path((geo["X_c"], y_rest - height))
    t_top = rng.uniform(0.03, max(0.031, D - 0.25 - T))
    rebound, e, g_r = rng.random() < 0.5, rng.uniform(0.05, 0.2), rng.uniform(15, 40)
    touches = []
    while t_top < D:
        path.then(t_top, (0, 0), (0, v0 / tr))
        path.then(t_top + tr, (0, v0), (0, a))
        t_c = t_top + T
        touches.append((t_c, v_c, "hammer_strike", geo["X_c"]))
        if rebound:   # a small hop held back by the wrist, then a soft second touch
            path.then(t_c, (0, -e * v_c), (0, g_r), y=y_rest)
            t_c += 2 * e * v_c / g_r
            touches.append((t_c, e * v_c, "settle", geo["X_c"]))
        path.then(t_c, (0, 0), y=y_rest)
        v_c, T, a, tr, v0, height = stroke()
        t_lift, t_up = t_c + rng.uniform(0.04, 0.15), rng.uniform(0.12, 0.25)
        a_up = 4 * height / t_up ** 2
        path.then(t_lift, (0, 0), (0, -a_up))
        path.then(t_lift + t_up / 2, (0, -a_up * t_up / 2), (0, a_up))
        path.then(t_lift + t_up, (0, 0), y=y_rest - height)
        t_top = t_lift + t_up + rng.uniform(0, 0.06)
    shape = Hammer(rng, hw_px, hh_px)
    hammer = Drawable(cam, path, shape, body=0, half=(hw_px / s, hh_px / s))
    hand = Drawable(cam, path, Hand(rng, max(3.0, hh_px * rng.uniform(0.9, 1.3)), shape.dir), offset=shape.grip)
    parts += [hammer, hand]
    return hammer, hh_px, dict(object="hammer_head", material="metal", motion="hammer", sound="hammer",
                                   touches=touches, y_contact=y_surf)


def scen_spin(rng, cam, geo, parts):
    s, D, W = cam["s"], geo["D"], geo["W"]
    r_px = rng.uniform(7, 20)
    r = r_px / s
    y_rest = geo["Yg"] - r
    for _ in range(200):   # thrown in: first touch at u_c, the arc before it inside the frame
        t_c, vy0 = rng.uniform(0.15, max(0.16, 0.5 * D)), rng.uniform(-2.5, 2.0)
        h = vy0 * t_c + 0.5 * G * t_c * t_c
        vx = rng.uniform(0.2, 1.5) * (1 if geo["u_c"] > W / 2 else -1)
        u0 = geo["u_c"] - vx * t_c * s
        rise = vy0 * vy0 / (2 * G) if vy0 < 0 else 0.0
        if h > 0 and (h + rise) * s + 2 * r_px + 2 <= geo["v_g"] and r_px <= u0 <= W - r_px:
            break
    path = Path((geo["X_c"] - vx * t_c, y_rest - h), (vx, vy0), (0, G))
    spin = Spin(rng.uniform(0, TAU), rng.choice([-1, 1]) * rng.uniform(4, 25))
    material = str(rng.choice(["rubber", "plastic"]))
    ball = Drawable(cam, path, Ball(rng, r_px, str(rng.choice(["segments", "spots"]))), body=0, spin=spin, half=(r, r))
    parts.append(ball)
    touches = bounce_on(rng, path, t_c, y_rest, rng.uniform(0.45, 0.8), D, spin, r, friction=0.85)
    return ball, r_px, dict(object=f"{material}_toy_ball", material=material, motion="free_fall",
                            sound=f"synth:{material}", touches=touches, y_contact=geo["Yg"])


def add_distractor(rng, cam, geo, size_px, parts):
    """A hand waving or a foot stepping in the frame at the same time; it makes no sound."""
    s, W = cam["s"], geo["W"]
    if rng.random() < 0.5:
        u = geo["u_c"] + rng.uniform(-0.25, 0.25) * W
        v = geo["v_g"] - rng.uniform(0.15, 0.45) * geo["H"]
        path = Wander(rng, ((u - cam["cx"]) / s, (v - cam["cy"]) / s), rng.uniform(0.3, 1.5))
        arm = (rng.uniform(-0.6, 0.6), -1) if rng.random() < 0.6 else (np.sign(u - W / 2) or 1, rng.uniform(-0.3, 0.3))
        parts.insert(0, Drawable(cam, path, Hand(rng, size_px * rng.uniform(1.0, 1.6), arm)))
        return "hand"
    away = rng.choice([-1, 1]) * rng.uniform(3, 6) * size_px + 30
    u = float(np.clip(geo["u_c"] + away, 0.08 * W, 0.92 * W))
    path = Path(((u - cam["cx"]) / s, geo["Yg"]))
    t = rng.uniform(0.0, 0.4 * geo["D"])
    length = size_px * rng.uniform(2.5, 4.0)
    stride = rng.choice([-1, 1]) * rng.uniform(1.0, 2.2) * length / s
    while t < geo["D"]:   # steps: a parabolic swing landing silently on the ground
        T, lift = rng.uniform(0.25, 0.4), rng.uniform(0.25, 0.7) * length / s
        path.then(t, (stride / T, -4 * lift / T), (0, 8 * lift / T ** 2), y=geo["Yg"])
        path.then(t + T, (0, 0), y=geo["Yg"])
        t += T + rng.uniform(0.1, 0.3)
    parts.insert(0, Drawable(cam, path, Foot(rng, length)))
    return "foot"


# ---------------------------------------------------------------- sound
SOUNDS = {   # modal band (Hz), decay times (s), mode count, noise-burst length (s), burst weight
    "wood": ((250, 2200), (0.006, 0.04), (3, 6), 0.0015, 0.8),
    "metal": ((700, 7500), (0.08, 0.5), (4, 8), 0.0006, 0.4),
    "rubber": ((90, 450), (0.004, 0.02), (2, 4), 0.003, 0.35),
    "plastic": ((400, 3500), (0.01, 0.06), (3, 6), 0.001, 0.6),
}


def add_impact(rng, out, material, t_arrival, gain):
    """Decaying modes plus a sharp noise burst, starting exactly at t_arrival (not at a sample)."""
    (flo, fhi), (dlo, dhi), (klo, khi), burst, weight = SOUNDS[material]
    k = rng.integers(klo, khi + 1)
    f = np.exp(rng.uniform(np.log(flo), np.log(fhi), k))[:, None]
    dec = np.exp(rng.uniform(np.log(dlo), np.log(dhi), k))[:, None]
    n0 = int(np.ceil(t_arrival * SR))
    n1 = min(len(out), n0 + int((6 * dec.max() + 0.02) * SR))
    if n0 >= n1:
        return
    tau = np.arange(n0, n1) / SR - t_arrival
    modal = (rng.uniform(0.3, 1.0, (k, 1)) * np.sin(TAU * f * tau) * np.exp(-tau / dec)).sum(0)
    crack = np.diff(rng.standard_normal(len(tau) + 1)) * np.exp(-tau / burst)
    sig = (1 - np.exp(-tau / 1.5e-4)) * (modal + 3 * weight * crack)
    out[n0:n1] += gain * sig / np.sqrt(np.mean(sig[: int(0.02 * SR)] ** 2))   # unit RMS over its first 20 ms


def make_audio(rng, n, events, snr_db):
    """Room tone (pink to brown, white mic floor, sometimes mains hum) and the impacts.

    snr_db is the loudest impact's RMS over its first 20 ms against the room tone."""
    w = np.fft.rfft(rng.standard_normal(n))
    f = np.fft.rfftfreq(n, 1 / SR)
    f[0] = f[1]
    tone = np.fft.irfft(w * f ** -rng.uniform(0.5, 1.0) * (f > 20), n)
    tone = tone / tone.std() + rng.uniform(0.1, 0.5) * rng.standard_normal(n)
    if rng.random() < 0.4:
        hz, t = rng.choice([50.0, 60.0]), np.arange(n) / SR
        tone += rng.uniform(0.2, 0.8) * sum(np.sin(TAU * hz * h * t + rng.uniform(0, TAU)) / h for h in (1, 2, 3))
    x = tone / tone.std() * 10 ** (-snr_db / 20)
    top = max([e["impact_speed_mps"] for e in events if e["audible"]], default=1.0)
    for e in events:
        if e["audible"]:
            gain = e["impact_speed_mps"] / top
            if e["sound"] == "hammer":   # steel head ringing on a wooden board
                add_impact(rng, x, "metal", e["t_audio_arrival_s"], gain), add_impact(rng, x, "wood", e["t_audio_arrival_s"], 0.6 * gain)
            else:
                add_impact(rng, x, e["sound"].split(":")[1], e["t_audio_arrival_s"], gain)
    return (x / np.abs(x).max() * 0.6 * 32767).astype(np.int16)


# ---------------------------------------------------------------- rendering
def scene_xy(sh, cam, rows, cols, off):
    """Scene coordinates of output sub-pixels (off: S offsets); the handheld shake is a
    rigid motion that changes from row to row."""
    y, x = rows[..., None].astype(np.float32) + off[:, 1], cols[..., None].astype(np.float32) + off[:, 0]
    if sh is None:
        return np.broadcast_arrays(x, y)
    dx, dy, th = (q[rows][..., None] for q in sh)
    xc, yc = x - cam["cx"], y - cam["cy"]
    return cam["cx"] + np.cos(th) * xc - np.sin(th) * yc + dx, cam["cy"] + np.sin(th) * xc + np.cos(th) * yc + dy


def subpixels(n):
    g = (np.arange(n) + 0.5) / n - 0.5
    return np.stack(np.meshgrid(g, g), -1).reshape(-1, 2).astype(np.float32)


SUB = {n: subpixels(n) for n in (1, 2, 3, 4)}


def coverage(d, sh, cam, rows, cols, t_rows, exposure, n_t, sub):
    """Mean coverage and premultiplied colour of pixels over sub-pixels and exposure sub-samples."""
    xs, ys = scene_xy(sh, cam, rows, cols, sub)
    lo = rows.min()   # the object's pose is evaluated once per row (rolling shutter)
    t = t_rows[lo:rows.max() + 1][None] + exposure * ((np.arange(n_t) + 0.5) / n_t)[:, None]
    u, v, ang = (q[:, rows - lo][..., None].astype(np.float32) for q in d.state(t))
    inside, rgb = d.shape.sample(xs[None] - u, ys[None] - v, ang)
    return inside.mean(axis=(0, 2)), (rgb * inside[..., None]).mean(axis=(0, 2))


def grow(m, r):
    for _ in range(r):
        g = m.copy()
        g[1:] |= m[:-1]
        g[:-1] |= m[1:]
        m = g.copy()
        m[:, 1:] |= g[:, :-1]
        m[:, :-1] |= g[:, 1:]
    return m


def draw(d, sh, cam, reg, t_rows, exposure, n_t, sub, blur_px):
    """Coverage over a region. Big regions (arms, legs, handles) are sampled finely only in a
    band around their edges as wide as the motion blur; elsewhere one centre sample decides."""
    r0, r1, c0, c1 = reg
    rr, cc = np.mgrid[r0:r1, c0:c1]
    if rr.size <= 2500:
        a, pm = coverage(d, sh, cam, rr.ravel(), cc.ravel(), t_rows, exposure, n_t, sub)
        return a.reshape(rr.shape), pm.reshape(rr.shape + (3,))
    a, pm = coverage(d, sh, cam, rr.ravel(), cc.ravel(), t_rows + exposure / 2, 0.0, 1, SUB[1])
    a, pm = a.reshape(rr.shape), pm.reshape(rr.shape + (3,))
    inside = a > 0.5
    band = grow(inside, int(np.ceil(blur_px / 2 + 1.5))) & grow(~inside, int(np.ceil(blur_px / 2 + 1.5)))
    if band.any():
        a[band], pm[band] = coverage(d, sh, cam, rr[band], cc[band], t_rows, exposure, n_t, sub)
    return a, pm


def region(d, t_lo, t_hi, pad, W, H):
    u, v, vel = d.uv(np.linspace(t_lo, t_hi, 9))
    x0, y0, x1, y1 = d.shape.box
    m = pad + 2 + np.abs(vel).max() * (t_hi - t_lo) / 8
    reg = (max(int(np.floor(v.min() + y0 - m)), 0), min(int(np.ceil(v.max() + y1 + m)) + 1, H),
           max(int(np.floor(u.min() + x0 - m)), 0), min(int(np.ceil(u.max() + x1 + m)) + 1, W))
    return reg if reg[0] < reg[1] and reg[2] < reg[3] else None


def shadow(img, sh, cam, geo, d, light, dark, t, pad):
    """Soft cast shadow on the ground plane: one darkening factor for all channels."""
    (X, Y), hw, hh = d.path.eval(t)[0], d.half_w, d.half_h
    hgt = max(0.0, geo["Yg"] - Y - hh)
    zs = geo["Z"] + hgt * light[1]
    u, v = cam["cx"] + cam["fx"] * (X + hgt * light[0]) / zs, cam["cy"] + cam["fx"] * geo["Yg"] / zs
    a = (hw + 0.3 * hgt) * cam["fx"] / zs
    b = max(a * geo["Yg"] / zs, 1.2)   # foreshortened by the view down onto the ground
    soft = 0.2 + 0.6 * hgt / (hgt + hw)
    H, W = img.shape[:2]
    r0, r1 = max(int(v - b * 2 - pad), 0), min(int(v + b * 2 + pad) + 1, H)
    c0, c1 = max(int(u - a * 2 - pad), 0), min(int(u + a * 2 + pad) + 1, W)
    if r0 >= r1 or c0 >= c1:
        return
    xs, ys = scene_xy(sh, cam, *np.mgrid[r0:r1, c0:c1], SUB[1])
    rho = np.hypot((xs[..., 0] - u) / a, (ys[..., 0] - v) / b)
    k = np.clip((1 + soft - rho) / (2 * soft), 0, 1)
    alpha = dark / (1 + hgt / (6 * hw)) * k * k * (3 - 2 * k) * (ys[..., 0] >= geo["v_w"])
    img[r0:r1, c0:c1] *= (1 - alpha)[..., None]


def bg_view(bg, sh, M, cam, grid):
    """The frame's view of the pre-rendered background (bilinear, float32: the per-frame hot spot)."""
    H, W = grid[0].shape
    if sh is None:
        return bg[M:M + H, M:M + W].copy()
    dx, dy, th = (q[:, None].astype(np.float32) for q in sh)
    c, s = np.cos(th), np.sin(th)
    xc, yc = grid
    xs = np.clip(xc * c - yc * s + (cam["cx"] + M + dx), 0, bg.shape[1] - 1.001)
    ys = np.clip(xc * s + yc * c + (cam["cy"] + M + dy), 0, bg.shape[0] - 1.001)
    x0, y0 = np.floor(xs), np.floor(ys)
    fx, fy = (xs - x0)[..., None], (ys - y0)[..., None]
    i, wb = y0.astype(np.int32) * bg.shape[1] + x0.astype(np.int32), bg.shape[1]
    px = bg.reshape(-1).view(np.dtype((np.void, 12)))   # one gather moves a whole RGB pixel
    a, b, c, d = (px.take(i + o).view(np.float32).reshape(H, W, 3) for o in (0, 1, wb, wb + 1))
    top = a + (b - a) * fx
    return top + (c + (d - c) * fx - top) * fy


# ---------------------------------------------------------------- one clip
SCENES = {"drop": scen_drop, "block": scen_block, "hammer": scen_hammer, "spin": scen_spin}


def make_clip(args, idx, clip_id, fps, scenario, out):
    rng = np.random.default_rng([args.seed, idx])   # clip idx is the same whatever --clips says
    W, H = args.size
    hfov = rng.uniform(60, 75)
    fx = W / 2 / np.tan(np.radians(hfov) / 2)
    cx, cy = (W - 1) / 2, (H - 1) / 2
    dist = float(np.exp(rng.uniform(np.log(7), np.log(50))))
    N = int(np.ceil(rng.uniform(0.6, 1.2) * fps))
    D = N / fps
    u_c, v_g = rng.uniform(0.3, 0.7) * W, rng.uniform(0.62, 0.86) * H
    Z = dist / np.linalg.norm([(u_c - cx) / fx, (v_g - cy) / fx, 1.0])   # the first touch is dist away
    cam = dict(fx=fx, cx=cx, cy=cy, s=fx / Z)
    gap = 0.0 if rng.random() < 0.5 else rng.uniform(0, 0.15)   # wall right behind, or a little farther
    geo = dict(D=D, W=W, H=H, u_c=u_c, v_g=v_g, X_c=(u_c - cx) / cam["s"], Yg=(v_g - cy) / cam["s"], Z=Z,
               Z_w=Z * (1 + gap), v_w=cy + (v_g - cy) / (1 + gap), board=None)
    parts = []
    body, size_px, info = SCENES[scenario](rng, cam, geo, parts)
    distractor = add_distractor(rng, cam, geo, size_px, parts) if rng.random() < args.distractor_rate else ""
    readout = 0.0
    if rng.random() < args.rolling_rate:   # a sensor cannot read out slower than its frame period
        hi = min(0.030, 0.9 / fps)
        readout = rng.uniform(min(0.005, 0.6 * hi), hi)
    exposure = float(np.exp(rng.uniform(np.log(1 / 4000), np.log(0.48 / fps))))
    shake = None
    if rng.random() < args.shake_rate:
        amp, rot = rng.uniform(1, 4), np.radians(rng.uniform(0.05, 0.3))
        f, ph, w = rng.uniform(0.4, 3.0, (3, 3)), rng.uniform(0, TAU, (3, 3)), rng.dirichlet(np.ones(3), 3)
        scale = np.array([amp, amp, rot])[:, None]
        shake = lambda t: tuple((scale * w * np.sin(TAU * f * t[:, None, None] + ph)).sum(-1).T)
    shadow_on = scenario != "hammer" and rng.random() < 0.6
    light, dark = (rng.uniform(-0.6, 0.6), -rng.uniform(0.1, 0.8)), rng.uniform(0.25, 0.6)   # shadow shift per metre of height
    crf, snr_db, noise = int(rng.integers(18, 29)), float(rng.uniform(15, 35)), (rng.uniform(0.5, 3), rng.uniform(0, 4))
    if args.crf is not None:   # drawn all the same, so the scenes stay those of the seed
        crf = args.crf
    M = 12 if shake else 0
    bg, environment = make_background(rng, cam, geo, W, H, M, geo["board"])

    events = []
    for t, speed, kind, x in info["touches"]:
        if t > D:
            continue
        pos = [float(x), float(info["y_contact"]), float(Z)]
        d = float(np.linalg.norm(pos))
        arrival = t + d / SOUND_MPS
        events.append(dict(body=0, kind=kind, t_contact_s=float(t), t_audio_arrival_s=arrival, distance_m=d,
                           impact_speed_mps=float(speed), position_m=pos,
                           audible=bool(speed >= AUDIBLE_MPS and arrival < D), sound=info["sound"]))
    if not events:
        raise GenError(f"{clip_id}: no contact inside the clip")
    pcm = make_audio(rng, int(round(D * SR)), events, snr_db)

    vid, truth_dir = os.path.join(out, "clips", clip_id + ".mp4"), os.path.join(out, "truth")
    with tempfile.TemporaryDirectory() as tmp:
        wav = os.path.join(tmp, "a.wav")
        with wave.open(wav, "wb") as wf:
            wf.setnchannels(1), wf.setsampwidth(2), wf.setframerate(SR), wf.writeframes(pcm.tobytes())
        cmd = ["ffmpeg", "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
               "-s", f"{W}x{H}", "-framerate", str(fps), "-i", "pipe:0", "-i", wav, "-map", "0:v", "-map", "1:a",
               "-c:v", "libx264", "-preset", "veryfast", "-crf", str(crf), "-pix_fmt", "yuv420p",
               "-c:a", "aac", "-b:a", "192k", "-ar", str(SR), "-f", "mp4", vid + ".part"]
        try:
            enc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
        except OSError as e:
            raise GenError(f"ffmpeg: {e.strerror}")
        mask_path = os.path.join(truth_dir, clip_id + "_mask.h5")
        track, shake_log = [], []
        grid = np.meshgrid(np.arange(W, dtype=np.float32) - cx, np.arange(H, dtype=np.float32) - cy)
        pad = (10 + 0.006 * (W + H)) if shake else 0.0   # beyond the shake: <= 4 px shift, <= 0.3 deg turn
        first_body = next(i for i, p in enumerate(parts) if p.body >= 0)
        parts_files = (vid + ".part", mask_path + ".part")
        try:
            with h5py.File(mask_path + ".part", "w") as h5:
                mset = h5.create_dataset("mask", (N, H, W), np.uint8, chunks=(1, H, W), compression="gzip")
                h5["t_s"] = np.arange(N) / fps
                for k in range(N):
                    t_rows = k / fps + readout * np.arange(H) / H          # row r starts exposing here
                    sh = shake(t_rows + exposure / 2) if shake else None
                    img = bg_view(bg, sh, M, cam, grid)
                    if shadow_on:
                        shadow(img, sh, cam, geo, body, light, dark, k / fps + readout * v_g / H + exposure / 2, pad)
                    span = (k / fps, k / fps + readout + exposure)
                    for d in parts:
                        reg = region(d, *span, pad, W, H)
                        if reg is None:
                            continue
                        blur = exposure * d.speed_px(np.linspace(*span, 5))
                        n_t = int(np.clip(np.ceil(blur / 0.25), 1, 32))   # a sub-sample per quarter pixel of blur
                        alpha, pm = draw(d, sh, cam, reg, t_rows, exposure, n_t, SUB[4 if n_t == 1 else 3 if n_t <= 4 else 2], blur)
                        r0, r1, c0, c1 = reg
                        img[r0:r1, c0:c1] = img[r0:r1, c0:c1] * (1 - alpha[..., None]) + pm
                    # Truth mask: the body's visible coverage at each row's mid-exposure, no blur.
                    own = np.zeros((H, W), np.float32)
                    for d in parts[first_body:]:
                        reg = region(d, span[0], span[1], pad, W, H)
                        if reg is None:
                            continue
                        r0, r1, c0, c1 = reg
                        a = draw(d, sh, cam, reg, t_rows + exposure / 2, 0.0, 1, SUB[4], 0.0)[0]
                        own[r0:r1, c0:c1] = own[r0:r1, c0:c1] * (1 - a) + (a if d.body >= 0 else 0)
                    mask = (own > 0.5).astype(np.uint8)
                    mset[k] = mask
                    rows, cols = np.nonzero(mask)
                    box = [int(cols.min()), int(rows.min()), int(cols.ptp() + 1), int(rows.ptp() + 1)] if len(rows) else [0, 0, 0, 0]
                    track.append(dict(t_s=k / fps, bbox=box, visible=bool(len(rows))))
                    if shake:
                        shake_log.append([float(q[H // 2]) for q in sh])
                    sigma = (noise[0] + noise[1] * np.sqrt(np.clip(img, 0, 1))) / 255
                    img += rng.standard_normal(img.shape, dtype=np.float32) * sigma
                    enc.stdin.write((np.clip(img, 0, 1) * 255 + 0.5).astype(np.uint8).tobytes())
            enc.stdin.close()
        except BrokenPipeError:
            pass   # ffmpeg stopped early; its exit status below says why
        except BaseException:
            enc.kill(), enc.wait()
            for part in parts_files:   # never leave a half-written clip behind
                if os.path.exists(part):
                    os.remove(part)
            raise
        if enc.wait() != 0:
            for part in parts_files:
                if os.path.exists(part):
                    os.remove(part)
            raise GenError(f"{vid}: ffmpeg failed: {enc.stderr.read().decode(errors='replace').strip()}")
        os.replace(vid + ".part", vid)
        os.replace(mask_path + ".part", mask_path)

    row = dict(clip_id=clip_id, video=f"clips/{clip_id}.mp4", lidar="", distance_m=round(events[0]["distance_m"], 4),
               object=info["object"], material=info["material"], motion=info["motion"], environment=environment, split="")
    truth = dict(schema_version=1, manifest=row,
                 camera=dict(fps=fps, width=W, height=H, zoom=1.0, pitch_deg=0.0, readout_s=readout, exposure_s=exposure),
                 sound=dict(temperature_c=TEMP_C, speed_of_sound_mps=SOUND_MPS, av_offset_s=0.0, snr_db=snr_db),
                 distance_m=events[0]["distance_m"], anchor=dict(range_m=0.0, center_m=[0.0, 0.0, 0.0]),
                 events=sorted(events, key=lambda e: e["t_contact_s"]), distractor_sounds=[], track=track,
                 mask_file=clip_id + "_mask.h5",
                 generator=dict(name="tests/independent/make_clips.py", seed=args.seed, index=idx, scenario=scenario,
                                hfov_deg=hfov, fx_px=fx, cx_px=cx, cy_px=cy, depth_m=Z, ground_row_px=v_g,
                                crf=crf, shake=bool(shake), distractor=distractor, shadow=shadow_on,
                                # per frame, at the middle row: scene = R(theta)(pixel - c) + c + (dx, dy)
                                shake_dx_dy_theta=shake_log))
    tpath = os.path.join(truth_dir, clip_id + ".json")
    with open(tpath + ".part", "w") as f:
        json.dump(truth, f, indent=1)
    os.replace(tpath + ".part", tpath)
    return row, truth


# ---------------------------------------------------------------- command line
def parse_args(argv):
    ap = argparse.ArgumentParser(description="Independent FBDepth test clips (shares nothing with fbd-simulate).")
    ap.add_argument("--out", required=True, help="dataset folder to write")
    ap.add_argument("--clips", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--fps", default="15,30,60,120,240", help="frame rates, given round-robin")
    ap.add_argument("--scenario", default=",".join(SCENARIOS), help="any of " + ",".join(SCENARIOS))
    ap.add_argument("--size", default="640x360", help="WxH (even numbers)")
    ap.add_argument("--distractor-rate", type=float, default=0.3)
    ap.add_argument("--shake-rate", type=float, default=0.3)
    ap.add_argument("--rolling-rate", type=float, default=0.5)
    ap.add_argument("--crf", type=int, default=None,
                    help="H.264 quality for every clip (0: lossless); default a draw from 18-28 per clip")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    try:
        a.fps = [int(x) for x in a.fps.split(",")]
        a.size = tuple(int(x) for x in a.size.lower().split("x"))
    except ValueError:
        raise GenError("command line: --fps needs integers, --size needs WxH")
    a.scenario = a.scenario.split(",")
    bad = [s for s in a.scenario if s not in SCENARIOS]
    if bad:
        raise GenError(f"command line: unknown scenario '{bad[0]}' (known: {', '.join(SCENARIOS)})")
    if len(a.size) != 2 or min(a.size) < 64 or a.size[0] % 2 or a.size[1] % 2:
        raise GenError("command line: --size must be WxH, even, at least 64x64")
    if a.crf is not None and not 0 <= a.crf <= 51:
        raise GenError("command line: --crf must lie in 0-51")
    if min(a.fps) < 1 or a.clips < 1 or a.seed < 0:
        raise GenError("command line: --fps, --clips must be positive and --seed not negative")
    return a


def write_atomic(path, text):
    with open(path + ".part", "w", newline="") as f:
        f.write(text)
    os.replace(path + ".part", path)


def keep_heap():
    """Keep numpy's frame-sized temporaries on the heap (glibc): otherwise each is mmap'd and
    unmapped per use, and in a VM the page faults cost several times the rendering itself."""
    try:
        libc = ctypes.CDLL("libc.so.6")
        libc.mallopt(-3, 1 << 25), libc.mallopt(-1, 1 << 30)   # M_MMAP_THRESHOLD, M_TRIM_THRESHOLD
    except (OSError, AttributeError):
        pass


def main(argv):
    args = parse_args(argv)
    keep_heap()
    for sub in ("clips", "truth"):
        try:
            os.makedirs(os.path.join(args.out, sub), exist_ok=True)
        except OSError as e:
            raise GenError(f"{args.out}: {e.strerror}")
    order = np.random.default_rng([args.seed, 1 << 30])
    scen = [s for _ in range(0, args.clips, len(args.scenario)) for s in order.permutation(args.scenario)]
    cols = ["clip_id", "video", "distance_m", "object", "material", "motion", "environment", "split"]
    lines, rig = [",".join(cols)], ["format_version = 1", f"temperature_c = {TEMP_C}", ""]
    clip_cam = []
    for i in range(args.clips):
        clip_id, fps, t0 = f"ind{i + 1:04d}", args.fps[i % len(args.fps)], time.time()
        row, tr = make_clip(args, i, clip_id, fps, str(scen[i]), args.out)
        lines.append(",".join(str(row[c]) for c in cols))
        c, g = tr["camera"], tr["generator"]
        rig += ["[[camera]]", f'name = "{clip_id}"', f"width = {c['width']}", f"height = {c['height']}",
                f"fx_px = {g['fx_px']:.4f}", f"fy_px = {g['fx_px']:.4f}", f"cx_px = {g['cx_px']}", f"cy_px = {g['cy_px']}",
                f"rolling_shutter_readout_s = {c['readout_s']:.6f}", f"exposure_s = {c['exposure_s']:.7f}", ""]
        clip_cam.append(f'"{clip_id}" = "{clip_id}"')
        if not args.quiet:
            ev = tr["events"]
            extras = [k for k, on in (("rolling", c["readout_s"] > 0), ("shake", g["shake"]), (g["distractor"], g["distractor"]),
                                      ("shadow", g["shadow"])) if on]
            print(f"{clip_id}: {scen[i]:6s} {fps:3d} fps {len(tr['track'])} frames d={tr['distance_m']:.1f} m "
                  f"{len(ev)} contacts ({sum(e['audible'] for e in ev)} audible) {' '.join(extras)} "
                  f"[{time.time() - t0:.1f} s]", flush=True)
    write_atomic(os.path.join(args.out, "manifest.csv"), "\n".join(lines) + "\n")
    # Each clip's own camera, so a build can be given the true readout and exposure (--rig).
    write_atomic(os.path.join(args.out, "rig.toml"), "\n".join(rig + ["[clip_camera]"] + clip_cam) + "\n")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except GenError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(1)
