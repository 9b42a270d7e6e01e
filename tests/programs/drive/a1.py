"""A1 test module for the Python driver (tests of `npar_toolkit.drive` / `npar-grade a1 --python`).

Correct: rgb2gray, conv2. Deliberately broken: imfilter forgets to return (None: a bad result),
imgradient raises ValueError (mismatched shapes), fspecial is a starter stub
(NotImplementedError). edge is not defined (missing). Expected outcome: a1.expect.json.
"""

import numpy as np


def rgb2gray(rgb):
    w = np.array([0.298936021293775, 0.587043074451121, 0.114020904255103])
    return np.round(np.asarray(rgb, dtype=np.float64) @ w) / 255.0


def conv2(A, B, shape="full"):
    (ma, na), (mb, nb) = A.shape, B.shape
    C = np.zeros((ma + mb - 1, na + nb - 1))
    for k in range(mb):
        for l in range(nb):
            C[k:k + ma, l:l + na] += B[k, l] * A
    if shape == "same":
        return C[mb // 2:mb // 2 + ma, nb // 2:nb // 2 + na]
    if shape == "valid":
        return C[mb - 1:ma, nb - 1:na]
    return C


def imfilter(A, h, boundary=0, size="same", mode="corr"):
    out = conv2(A, np.rot90(h, 2), "same")  # noqa: F841 - the bug: no return


def imgradient(A, method="sobel"):
    gx = conv2(A, np.array([[1.0, 0.0, -1.0]]), "valid")
    gy = conv2(A, np.array([[1.0], [0.0], [-1.0]]), "valid")
    return np.hypot(gx, gy), np.degrees(np.arctan2(-gy, gx))  # (H, W-2) vs (H-2, W)


def fspecial(type, *args):
    raise NotImplementedError
