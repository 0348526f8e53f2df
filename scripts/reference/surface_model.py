#!/usr/bin/python3
"""An independent model of stfx's surface sampling (docs/formats.md,
"Surfaces"), for tests/surface_reference_test.cpp: numpy only, written from
the documented semantics, sharing no code with stfx.

  surface_model.py VOLUME.raw W H D C SURFACES.toml K OUT_W OUT_H INTERP OUT.raw

VOLUME.raw holds D frames of W x H x C bytes, rows packed. Frame K of the
surface file's path is evaluated at the pixel centres ((i + 0.5) / OUT_W,
(j + 0.5) / OUT_H), each point rounded to 1/65536 voxel, and sampled with the
planes' rules (a point inside [-0.5, size - 0.5] on every axis, VTK's
tolerance, is interpolated with its neighbourhood clamped at the edges; a
point outside, or a pixel without a point, is background 0). INTERP is
nearest or linear. Writes OUT_H x OUT_W x C bytes.
"""
import math
import sys
import tomllib

import numpy as np

TOLERANCE = 7.62939453125e-06


def clamped_uniform(count, degree):
    inner = count - degree - 1
    return [0.0] * (degree + 1) + [k / (inner + 1) for k in range(1, inner + 1)] + [1.0] * (degree + 1)


def bspline_basis(knots, count, degree, x):
    """All `count` basis functions at the values x (array), Cox-de Boor."""
    knots = np.asarray(knots, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    # degree 0: half-open spans, the last non-empty span closed at its end
    n0 = len(knots) - 1
    basis = np.zeros((n0, x.size))
    last = max(k for k in range(n0) if knots[k] < knots[k + 1])
    for k in range(n0):
        if knots[k] < knots[k + 1]:
            inside = (x >= knots[k]) & (x < knots[k + 1])
            if k == last:
                inside |= x == knots[k + 1]
            basis[k] = inside
    for p in range(1, degree + 1):
        nxt = np.zeros((n0 - p, x.size))
        for k in range(n0 - p):
            left = knots[k + p] - knots[k]
            right = knots[k + p + 1] - knots[k + 1]
            term = np.zeros(x.size)
            if left > 0:
                term += (x - knots[k]) / left * basis[k]
            if right > 0:
                term += (knots[k + p + 1] - x) / right * basis[k + 1]
            nxt[k] = term
        basis = nxt
    return basis[:count]


def normalised(knots, count, degree):
    lo, hi = knots[degree], knots[count]
    return [(k - lo) / (hi - lo) for k in knots]


def spline_points(s, u, v, nurbs):
    m, n = s["size"]
    pts = np.array(s["points"], dtype=np.float64).reshape(n, m, 3)
    if nurbs:
        deg = s.get("degree", [min(3, m - 1), min(3, n - 1)])
        if isinstance(deg, int):
            deg = [deg, deg]
        w = np.array(s.get("weights", [1.0] * (m * n)), dtype=np.float64).reshape(n, m)
        ku = normalised(s["knots_u"], m, deg[0]) if "knots_u" in s else clamped_uniform(m, deg[0])
        kv = normalised(s["knots_v"], n, deg[1]) if "knots_v" in s else clamped_uniform(n, deg[1])
    else:
        deg = [m - 1, n - 1]
        w = np.ones((n, m))
        ku = clamped_uniform(m, deg[0])
        kv = clamped_uniform(n, deg[1])
    bu = bspline_basis(ku, m, deg[0], u)  # m x W
    bv = bspline_basis(kv, n, deg[1], v)  # n x H
    weight = np.einsum("jb,ia,ba->ji", bv.T, bu.T, w)
    out = np.einsum("jb,ia,ba,bac->jic", bv.T, bu.T, w, pts) / weight[..., None]
    return out, np.ones(weight.shape, dtype=bool)


def read_pgm(path):
    with open(path, "rb") as f:
        data = f.read()
    fields = data.split(maxsplit=4)
    assert fields[0] == b"P5"
    w, h, top = int(fields[1]), int(fields[2]), int(fields[3])
    pixels = np.frombuffer(fields[4][: w * h], dtype=np.uint8).reshape(h, w)
    return pixels.astype(np.float64) / top


def map_values(m, u, v):
    mh, mw = m.shape
    x = np.clip(u * mw - 0.5, 0, mw - 1)
    y = np.clip(v * mh - 0.5, 0, mh - 1)
    x0 = np.minimum(np.floor(x).astype(int), mw - 1)
    y0 = np.minimum(np.floor(y).astype(int), mh - 1)
    x1 = np.minimum(x0 + 1, mw - 1)
    y1 = np.minimum(y0 + 1, mh - 1)
    fx = (x - x0)[None, :]
    fy = (y - y0)[:, None]
    top = m[y0][:, x0] + (m[y0][:, x1] - m[y0][:, x0]) * fx
    bottom = m[y1][:, x0] + (m[y1][:, x1] - m[y1][:, x0]) * fx
    return top + (bottom - top) * fy


def read_obj(path):
    positions, uvs, tris = [], [], []
    for line in open(path):
        f = line.split()
        if not f:
            continue
        if f[0] == "v":
            positions.append([float(a) for a in f[1:4]])
        elif f[0] == "vt":
            uvs.append([float(a) for a in f[1:3]])
        elif f[0] == "f":
            corners = [c.split("/") for c in f[1:]]
            for k in range(1, len(corners) - 1):
                tris.append([corners[0], corners[k], corners[k + 1]])
    return positions, uvs, tris


def mesh_points(s, base, u, v):
    positions, uvs, tris = read_obj(resolve(base, s["file"]))
    uu, vv = np.meshgrid(u, v)
    out = np.zeros(uu.shape + (3,))
    has = np.zeros(uu.shape, dtype=bool)
    for tri in tris:  # the first triangle covering a pixel owns it
        p = [np.array(positions[int(c[0]) - 1]) for c in tri]
        t = [np.array(uvs[int(c[1]) - 1]) for c in tri]
        area = (t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[2][0] - t[0][0]) * (t[1][1] - t[0][1])
        if area == 0:
            continue
        wb = ((uu - t[0][0]) * (t[2][1] - t[0][1]) - (t[2][0] - t[0][0]) * (vv - t[0][1])) / area
        wc = ((t[1][0] - t[0][0]) * (vv - t[0][1]) - (uu - t[0][0]) * (t[1][1] - t[0][1])) / area
        wa = 1 - wb - wc
        inside = (wa >= -1e-12) & (wb >= -1e-12) & (wc >= -1e-12) & ~has
        point = wa[..., None] * p[0] + wb[..., None] * p[1] + wc[..., None] * p[2]
        out[inside] = point[inside]
        has |= inside
    return out, has


def resolve(base, path):
    import os.path

    return path if os.path.isabs(path) else os.path.join(os.path.dirname(base), path)


def surface_points(s, base, extent, u, v):
    """(H, W, 3) points and (H, W) has-point mask of one surface."""
    X, Y, D = extent
    kind = s["kind"]
    uu, vv = np.meshgrid(u, v)
    if kind == "plane":
        o, a, b = (np.array(s[k], dtype=np.float64) for k in ("origin", "u", "v"))
        pts = o + (uu * X)[..., None] * a + (vv * Y)[..., None] * b
        return pts, np.ones(uu.shape, dtype=bool)
    if kind == "heightfield":
        m = map_values(read_pgm(resolve(base, s["map"])), u, v)
        t = s["t_black"] + (s["t_white"] - s["t_black"]) * m
        return np.stack([uu * X - 0.5, vv * Y - 0.5, t], axis=-1), np.isfinite(t)
    if kind == "quadric":
        a = s["coefficients"]
        x, y = uu * X - 0.5, vv * Y - 0.5
        unit = s.get("space", "voxel") == "unit"
        px = -1 + 2 * x / (X - 1) if unit else x
        py = -1 + 2 * y / (Y - 1) if unit else y
        qa = a[2]
        qb = a[4] * py + a[5] * px + a[8]
        qc = a[0] * px**2 + a[1] * py**2 + a[3] * px * py + a[6] * px + a[7] * py + a[9] - s.get("value", 0)
        with np.errstate(invalid="ignore", divide="ignore"):
            if qa == 0:
                r1 = r2 = -qc / qb
                has = qb != 0
            else:
                disc = qb * qb - 4 * qa * qc
                has = disc >= 0
                sq = np.sqrt(np.where(has, disc, 0))
                r1 = (-qb - sq) / (2 * qa)
                r2 = (-qb + sq) / (2 * qa)
            t = np.minimum(r1, r2) if s.get("root", "low") == "low" else np.maximum(r1, r2)
        if unit:
            t = (t + 1) * (D - 1) / 2
        has &= np.isfinite(t)
        return np.stack([x, y, np.where(has, t, 0)], axis=-1), has
    if kind in ("bezier", "nurbs"):
        return spline_points(s, u, v, kind == "nurbs")
    if kind == "mesh":
        return mesh_points(s, base, u, v)
    raise SystemExit("unknown kind " + kind)


def frame_points(doc, base, extent, k, u, v):
    keys = doc["surface"]
    between = doc.get("between", "warp")
    n = doc.get("slices", len(keys))
    if between == "explicit":
        return surface_points(keys[k], base, extent, u, v)
    pos = k * (len(keys) - 1) / (n - 1) if n > 1 else 0.0
    seg = min(int(pos), len(keys) - 2)
    s = pos - seg if k < n - 1 else 1.0
    if k >= n - 1:
        seg = len(keys) - 2
    a, ha = surface_points(keys[seg], base, extent, u, v)
    if between == "parallel":
        raise SystemExit("parallel is not modelled here")
    b, hb = surface_points(keys[seg + 1], base, extent, u, v)
    if s == 0:
        return a, ha
    if s == 1:
        return b, hb
    return (1 - s) * a + s * b, ha & hb


def sample(volume, pts, has, interp):
    D, H, W, C = volume.shape
    x, y, t = pts[..., 0], pts[..., 1], pts[..., 2]
    inside = has & (x >= -0.5 - TOLERANCE) & (x <= W - 0.5 + TOLERANCE)
    inside &= (y >= -0.5 - TOLERANCE) & (y <= H - 0.5 + TOLERANCE)
    inside &= (t >= -0.5 - TOLERANCE) & (t <= D - 0.5 + TOLERANCE)
    x, y, t = (np.where(inside, a, 0) for a in (x, y, t))
    out = np.zeros(x.shape + (C,), dtype=np.float64)
    if interp == "nearest":
        ix = np.clip(np.floor(x + 0.5).astype(int), 0, W - 1)
        iy = np.clip(np.floor(y + 0.5).astype(int), 0, H - 1)
        it = np.clip(np.floor(t + 0.5).astype(int), 0, D - 1)
        out = volume[it, iy, ix].astype(np.float64)
    else:
        x0, y0, t0 = (np.floor(a).astype(int) for a in (x, y, t))
        fx, fy, ft = x - x0, y - y0, t - t0
        for dt in (0, 1):
            for dy in (0, 1):
                for dx in (0, 1):
                    w = (fx if dx else 1 - fx) * (fy if dy else 1 - fy) * (ft if dt else 1 - ft)
                    tap = volume[np.clip(t0 + dt, 0, D - 1), np.clip(y0 + dy, 0, H - 1), np.clip(x0 + dx, 0, W - 1)]
                    out += w[..., None] * tap
        out = np.floor(out + 0.5)
    out[~inside] = 0
    return np.clip(out, 0, 255).astype(np.uint8)


def main():
    raw, W, H, D, C, toml_path, k, ow, oh, interp, out_path = sys.argv[1:]
    W, H, D, C, k, ow, oh = (int(a) for a in (W, H, D, C, k, ow, oh))
    volume = np.fromfile(raw, dtype=np.uint8).reshape(D, H, W, C)
    with open(toml_path, "rb") as f:
        doc = tomllib.load(f)
    u = (np.arange(ow) + 0.5) / ow
    v = (np.arange(oh) + 0.5) / oh
    pts, has = frame_points(doc, toml_path, (W, H, D), k, u, v)
    big = np.abs(pts).max(axis=-1) >= 32767
    has &= ~big
    pts = np.floor(np.where(has[..., None], pts, 0) * 65536 + 0.5) / 65536  # the grid's 16.16 points, half up
    sample(volume, pts, has, interp).tofile(out_path)


if __name__ == "__main__":
    main()
