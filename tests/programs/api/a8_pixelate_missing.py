"""A8, a missing function: `pixelate` is not defined, so postprocess and pixelart cannot
run (no stand-in): one cause, one report row per photo, saying "defines no function"."""

import numpy as np

WHITE = np.array([0.95047, 1.0, 1.08883])
RGB2XYZ = np.array([[0.412453, 0.357580, 0.180423],
                    [0.212671, 0.715160, 0.072169],
                    [0.019334, 0.119193, 0.950227]])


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
