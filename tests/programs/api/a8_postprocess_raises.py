"""A8, one API error: `postprocess` raises (both settings). palette.npy and
palette_11x16.npy are not written; pixelart gets the driver's post-process: one cause,
one report row per photo."""

import numpy as np

WHITE = np.array([0.95047, 1.0, 1.08883])
RGB2XYZ = np.array([[0.412453, 0.357580, 0.180423],
                    [0.212671, 0.715160, 0.072169],
                    [0.019334, 0.119193, 0.950227]])


def pixelate(lab, width, height, colors, **constants):
    rows, cols = lab.shape[:2]
    cell_r = np.minimum(np.arange(rows) * height // rows, height - 1)
    cell_c = np.minimum(np.arange(cols) * width // cols, width - 1)
    labels = cell_r[:, None] * width + cell_c[None, :]
    n = width * height
    counts = np.bincount(labels.ravel(), minlength=n)
    means = np.stack([np.bincount(labels.ravel(), lab[..., k].ravel(), n) for k in range(3)], 1)
    means = means / np.maximum(counts, 1)[:, None]
    order = np.argsort(means[:, 0], kind="stable")
    palette = np.array([means[part].mean(0) for part in np.array_split(order, colors)])
    for _ in range(10):
        nearest = np.argmin(((means[:, None] - palette[None]) ** 2).sum(-1), axis=1)
        for k in range(len(palette)):
            if np.any(nearest == k):
                palette[k] = means[nearest == k].mean(0)
    nearest = np.argmin(((means[:, None] - palette[None]) ** 2).sum(-1), axis=1)
    return labels.astype(np.int32), palette, nearest


def postprocess(palette, saturation):
    raise ValueError("no palette")


def pixelart(drawn, palette):
    return palette[drawn]
