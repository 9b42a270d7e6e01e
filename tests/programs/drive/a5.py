"""A5 test module for the driver (numpy + Pillow only): voronoi_cells and mosaic are correct;
density returns rho flattened to (H * W,) (bad_result: the driver gives lloyd the course's
1 - gray); lloyd and stipple are not defined (missing), so the driver labels the handed-out
initial points (written as sites.npy, its stand-in) and the cells and the mosaic are still
graded."""

import numpy as np


def density(gray):
    return (1.0 - np.asarray(gray, dtype=np.float64)).ravel()  # deliberate: not (H, W)


def voronoi_cells(sites, shape):
    h, w = shape
    s = np.asarray(sites, dtype=np.float64)
    b = np.stack([-2.0 * s[:, 0], -2.0 * s[:, 1], (s * s).sum(1)])
    ys, xs = np.mgrid[0:h, 0:w]
    p = np.stack([xs.ravel() + 0.5, ys.ravel() + 0.5, np.ones(h * w)], axis=1)
    labels = np.empty(h * w, dtype=np.int64)
    for start in range(0, h * w, 8192):
        labels[start:start + 8192] = np.argmin(p[start:start + 8192] @ b, axis=1)
    return labels.reshape(h, w)


def mosaic(rgb, cells):
    labels = np.asarray(cells).ravel()
    count = np.bincount(labels)
    out = np.empty_like(rgb)
    for k in range(3):
        mean = np.bincount(labels, weights=rgb[..., k].ravel()) / np.maximum(count, 1)
        out[..., k] = mean[labels].reshape(cells.shape)
    return out
