"""A2, a layout mistake: `subdivide` returns its regions as (4, N) (one row per corner
coordinate). The driver writes and uses them as (N, 4), with a
note, and passes them on as (N, 4), as the handout says; render_dots, render_edges,
render_tiles are missing and render_loops is a stub."""

import math

import numpy as np
from PIL import Image, ImageDraw


def subdivide(gray, depth):
    rho = 1.0 - np.asarray(gray, dtype=np.float64)
    h, w = rho.shape
    s = np.zeros((h + 1, w + 1))
    s[1:, 1:] = rho.cumsum(0).cumsum(1)
    s = s.tolist()
    tol = 1e-12 * s[h][w]

    def ink(x, y):  # bilinear interpolation of the cumulative table
        x, y = min(max(x, 0.0), w), min(max(y, 0.0), h)
        c, r = min(int(x), w - 1), min(int(y), h - 1)
        u, t = x - c, y - r
        top = (1 - u) * s[r][c] + u * s[r][c + 1]
        return (1 - t) * top + t * ((1 - u) * s[r + 1][c] + u * s[r + 1][c + 1])

    def cut(g, lo, hi):
        g_lo, g_hi = g(lo), g(hi)
        if g_hi - g_lo <= tol:
            return (lo + hi) / 2
        target = (g_lo + g_hi) / 2
        first, last = math.floor(lo) + 1, math.ceil(hi) - 1
        a, b = first, last + 1
        while a < b:
            m = (a + b) // 2
            a, b = (a, m) if g(m) >= target else (m + 1, b)
        right, left = (a if a <= last else hi), (a - 1 if a > first else lo)
        slope = g(right) - g(left)
        return right if slope <= 0 else left + (target - g(left)) / slope * (right - left)

    out = []

    def divide(x0, y0, x1, y1, k):
        if k == 0:
            out.append((x0, y0, x1, y1))
        elif x1 - x0 >= y1 - y0:
            x = cut(lambda p: ink(p, y1) - ink(p, y0), x0, x1)
            divide(x0, y0, x, y1, k - 1)
            divide(x, y0, x1, y1, k - 1)
        else:
            y = cut(lambda p: ink(x1, p) - ink(x0, p), y0, y1)
            divide(x0, y0, x1, y, k - 1)
            divide(x0, y, x1, y1, k - 1)

    divide(0.0, 0.0, float(w), float(h), depth)
    return np.array(out).T


def centres(regions):
    return np.column_stack([(regions[:, 0] + regions[:, 2]) / 2,
                            (regions[:, 1] + regions[:, 3]) / 2])


def tour(points):
    # The mistake: the points in visiting order, not the permutation of their indices.
    return np.arange(len(points))


def _unused_render_dots(points, shape, dot_radius):
    h, w = shape
    yy, xx = np.mgrid[0:h, 0:w] + 0.5
    img = np.ones((h, w))
    for x, y in points:
        r0, r1 = max(int(y - dot_radius - 1), 0), min(int(y + dot_radius + 2), h)
        c0, c1 = max(int(x - dot_radius - 1), 0), min(int(x + dot_radius + 2), w)
        d = np.hypot(xx[r0:r1, c0:c1] - x, yy[r0:r1, c0:c1] - y)
        img[r0:r1, c0:c1] = np.minimum(img[r0:r1, c0:c1], np.clip(d - dot_radius + 0.5, 0, 1))
    return img


def render_loops(regions, shape, line_width, inset):
    raise NotImplementedError


def render_path(points, order, shape, line_width):
    h, w = shape
    k = 4  # supersampling
    img = Image.new("L", (w * k, h * k), 255)
    xy = [(float(x) * k, float(y) * k) for x, y in points[order]]
    ImageDraw.Draw(img).line(xy + xy[:1], fill=0, width=max(1, round(line_width * k)))
    return img.resize((w, h), Image.BOX)
