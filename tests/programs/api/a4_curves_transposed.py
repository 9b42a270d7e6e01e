"""A4, a layout mistake: `trace_curves` returns its curve map transposed, curve[x, y].
On the non-square chelsea the driver writes and uses it transposed back, with a note, and so
it does on the square astronaut, where the seeds tell (each lies on the map only read as
curve[x, y]); label_regions and mosaic are correct."""

import math

import numpy as np


def trace_curves(etf, seeds, field="etf", step=1.0, max_steps=500, charge_scale=5e-4):
    h, w = etf.shape[:2]
    curve = np.zeros((h, w), dtype=bool)
    for i, (sx, sy) in enumerate(np.asarray(seeds, dtype=float).tolist()):
        if not (0 <= sx < w and 0 <= sy < h) or curve[int(sy), int(sx)]:
            continue
        r0, c0 = int(sy), int(sx)
        curve[r0, c0] = True
        n = math.hypot(etf[r0, c0, 0], etf[r0, c0, 1])
        d0 = (etf[r0, c0, 0] / n, etf[r0, c0, 1] / n) if n > 0 else (1.0, 0.0)
        sign = 1.0 if i % 2 == 0 else -1.0
        for dx, dy in (d0, (-d0[0], -d0[1])):
            px, py, r, c = sx, sy, r0, c0
            for t in range(min(max_steps, 500)):
                if field == "lorentz":
                    q = sign * charge_scale * (500 - t) ** 0.8
                    vx, vy = dx - q * dy, dy + q * dx
                    n = math.hypot(vx, vy)
                    dx, dy = vx / n, vy / n
                else:
                    ex, ey = float(etf[r, c, 0]), float(etf[r, c, 1])
                    n = math.hypot(ex, ey)
                    if n > 0:
                        s = -1.0 if ex * dx + ey * dy < 0 else 1.0
                        dx, dy = s * ex / n, s * ey / n
                px, py = px + step * dx, py + step * dy
                if not (0 <= px < w and 0 <= py < h):
                    break
                if (int(py), int(px)) != (r, c):
                    r, c = int(py), int(px)
                    if curve[r, c]:
                        break
                    curve[r, c] = True
    return curve.T


def label_regions(curves):
    h, w = curves.shape
    labels = np.full((h, w), -1, dtype=np.int32)
    k = 0
    for r0, c0 in zip(*np.nonzero(~curves)):
        if labels[r0, c0] >= 0:
            continue
        labels[r0, c0] = k
        stack = [(r0, c0)]
        while stack:
            y, x = stack.pop()
            for ny, nx in ((y - 1, x), (y + 1, x), (y, x - 1), (y, x + 1)):
                if 0 <= ny < h and 0 <= nx < w and not curves[ny, nx] and labels[ny, nx] < 0:
                    labels[ny, nx] = k
                    stack.append((ny, nx))
        k += 1
    return labels, k


def mosaic(rgb, labels):
    labels = np.asarray(labels)
    inside = labels >= 0
    out = np.zeros(rgb.shape)
    flat = labels[inside]
    count = np.bincount(flat)
    for k in range(3):
        mean = np.bincount(flat, weights=rgb[..., k][inside]) / np.maximum(count, 1)
        out[..., k][inside] = mean[flat]
    return out
