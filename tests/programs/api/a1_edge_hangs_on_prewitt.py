"""A1, a hang after a call that returned: `edge` returns for sobel and never returns for
prewitt. The stderr tail names the call that returned by its files; the edge files after
it are blamed on the kill, one row."""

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



def edge(a, method="sobel"):
    if method == "sobel":
        return np.zeros(a.shape, dtype=bool), 0.5
    while True:
        pass
