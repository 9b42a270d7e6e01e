"""A5, one API error: `lloyd` raises. sites.npy is not written and `stipple` is not run;
`voronoi_cells` labels the initial points so that the mosaic is graded: one cause, one
report row per photo."""

import numpy as np



def density(gray):
    return 1.0 - np.asarray(gray, dtype=np.float64)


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


def lloyd(initial_points, rho, max_iterations, epsilon):
    raise ValueError("bad sites")


def stipple(sites, shape, dot_radius):
    return np.ones(shape)
