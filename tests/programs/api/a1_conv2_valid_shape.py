"""A1, a wrong shape: `conv2(..., "valid")` returns the full convolution. The message on
conv2_valid.npy names the function as well as the file."""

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
        return C
    return C


