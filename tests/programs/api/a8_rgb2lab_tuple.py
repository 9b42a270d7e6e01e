"""A8, a layout mistake: `rgb2lab` returns the tuple (L, a, b) instead of an (H, W, 3)
array (the rest is tests/programs/drive/a8.py). The driver stacks it channels last, with a
note (before: replaced by the driver's conversion without a trace)."""
import numpy as np

WHITE = np.array([0.95047, 1.0, 1.08883])
RGB2XYZ = np.array([[0.412453, 0.357580, 0.180423],
                    [0.212671, 0.715160, 0.072169],
                    [0.019334, 0.119193, 0.950227]])


def rgb2lab(rgb):
    rgb = np.asarray(rgb, dtype=np.float64)
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    xyz = linear @ RGB2XYZ.T / WHITE
    e = (6 / 29) ** 3
    f = np.where(xyz > e, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    # deliberate: the channels as a tuple, not stacked (H, W, 3)
    return 116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])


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
    lab = np.asarray(palette, float) * [1.0, saturation, saturation]
    fy = (lab[:, 0] + 16) / 116
    f = np.stack([fy + lab[:, 1] / 500, fy, fy - lab[:, 2] / 200], axis=-1)
    d = 6 / 29
    xyz = np.where(f > d, f ** 3, 3 * d * d * (f - 4 / 29)) * WHITE
    linear = np.clip(xyz @ np.linalg.inv(RGB2XYZ).T, 0, 1)
    srgb = np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * linear ** (1 / 2.4) - 0.055)
    return np.clip(np.rint(srgb * 255), 0, 255).astype(np.uint8)


def pixelart(drawn, palette):
    return palette[drawn]
