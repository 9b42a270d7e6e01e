"""The A3 test modules' shared ETF (Eqs. 1-5, 'replicate' Sobel borders, the < r disk):
a correct `edge_tangent_flow`, and `threshold` (Eq. 10). Imported by the modules beside it,
as a student's own helper module would be (the driver puts the module's folder first on
sys.path). numpy only."""

import numpy as np


def edge_tangent_flow(gray, radius=5.0, eta=1.0, iterations=3):
    h, w = gray.shape
    p = np.pad(np.asarray(gray, dtype=np.float64), 1, mode="edge")
    gx = (p[:-2, 2:] + 2 * p[1:-1, 2:] + p[2:, 2:]) - (p[:-2, :-2] + 2 * p[1:-1, :-2] + p[2:, :-2])
    gy = (p[2:, :-2] + 2 * p[2:, 1:-1] + p[2:, 2:]) - (p[:-2, :-2] + 2 * p[:-2, 1:-1] + p[:-2, 2:])
    mag = np.hypot(gx, gy)
    t = np.zeros((h, w, 2))
    on = mag > 1e-12
    t[on, 0] = -gy[on] / mag[on]
    t[on, 1] = gx[on] / mag[on]
    ghat = mag / mag.max() if mag.max() > 1e-12 else np.zeros_like(mag)
    e = np.exp(2.0 * eta * ghat)
    reach = int(np.ceil(radius))
    offsets = [(dr, dc) for dr in range(-reach, reach + 1) for dc in range(-reach, reach + 1)
               if dr * dr + dc * dc < radius * radius]
    for _ in range(iterations):
        s = np.zeros_like(t)
        for dr, dc in offsets:
            if abs(dr) >= h or abs(dc) >= w:
                continue
            r0, r1 = max(0, -dr), min(h, h - dr)
            c0, c1 = max(0, -dc), min(w, w - dc)
            own = t[r0:r1, c0:c1]
            other = t[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
            eo = e[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
            weight = np.sum(own * other, axis=-1) * eo / (eo + e[r0:r1, c0:c1])
            s[r0:r1, c0:c1] += weight[..., None] * other
        norm = np.hypot(s[..., 0], s[..., 1])
        t = np.where(norm[..., None] > 0, s / np.where(norm > 0, norm, 1.0)[..., None], 0.0)
    return t


def threshold(H, tau=0.99):
    return ~((H < 0) & (1.0 + np.tanh(H) < tau))
