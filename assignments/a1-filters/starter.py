"""Assignment 1 — Convolution and edge detection: the functions you write (starter).

Copy this file (e.g. to `utils.py`), replace every `raise NotImplementedError` by your code and
run it on the fixture photos:

    npar-grade a1 --python utils.py                                   # every photo, graded
    python -m npar_toolkit.drive a1 utils.py fixtures/inputs/camera.png a1/camera   # one photo

The driver calls these functions and writes the files of "What you submit" (the handout,
assignments/a1-filters/README.md); it passes copies of its arrays. Use numpy (and Pillow if you
like) only. Indices are 0-based; every array is float64 unless said otherwise. A function you
have not written yet only costs the checks of the files it computes.
"""

import numpy as np


def rgb2gray(rgb):
    """MATLAB's `im2double(rgb2gray(I))` (handout: Conventions) -> gray.npy.

    rgb: uint8 array (H, W, 3), the photo as `np.asarray(Image.open(f).convert("RGB"))`.
    Returns float64 (H, W) in [0, 1]:
    `round(0.298936021293775 R + 0.587043074451121 G + 0.114020904255103 B) / 255`.
    (Gray on 0..255 is accepted too: the driver divides it by 255 and says so.)
    Every other file is computed from the gray image you return here.
    """
    raise NotImplementedError


def conv2(A, B, shape="full"):
    """MATLAB's `conv2(A, B, shape)` (handout: The functions, conv2) -> conv2_<shape>.npy.

    A: float64 (ma, na), the image; B: float64 (mb, nb), the kernel (the driver passes the
    4x3 kernel K). A true convolution: `C[i, j] = sum_k sum_l A[k, l] * B[i - k, j - l]`,
    zero outside A (the kernel flipped in both directions).
    shape: "full" -> (ma + mb - 1, na + nb - 1); "same" -> (ma, na), the part of "full"
    starting at row mb // 2 and column nb // 2; "valid" -> (max(ma - mb + 1, 0),
    max(na - nb + 1, 0)), the positions where B lies wholly inside A.
    Returns float64 2-D.
    """
    raise NotImplementedError


def imfilter(A, h, boundary=0, size="same", mode="corr"):
    """MATLAB's `imfilter(A, h, boundary, size, mode)` (handout: The functions, imfilter)
    -> imfilter_zero / _symmetric / _replicate / _circular / _conv / _full.npy.

    A: float64 (m, n); h: float64 (mh, nh) kernel.
    Correlation by default: `out[i, j] = sum_k sum_l h[k, l] * A'[i + k - cr, j + l - cc]`
    with the centre (cr, cc) = ((mh - 1) // 2, (nh - 1) // 2) and A' the image extended by
    `boundary`: a number X (default 0: zeros), "symmetric" (mirror, border pixel repeated),
    "replicate" (nearest border pixel) or "circular" (periodic).
    mode: "corr" or "conv" (the kernel rotated by 180 degrees first, np.rot90(h, 2)).
    size: "same" -> (m, n); "full" -> (m + mh - 1, n + nh - 1), the image padded by
    size(h) - 1 on every side.
    The driver calls imfilter(I, K, b) for b = 0, "symmetric", "replicate", "circular",
    imfilter(I, K, "symmetric", mode="conv") and imfilter(I, K, "replicate", size="full").
    Returns float64 2-D.
    """
    raise NotImplementedError


def fspecial(type, *args):
    """MATLAB's `fspecial(type, ...)` (handout: The functions, fspecial) -> fspecial_<type>.npy.

    type: "average", "disk", "gaussian", "laplacian", "log", "motion", "prewitt", "sobel" or
    "unsharp"; args: MATLAB's positional parameters (hsize, sigma, radius, alpha, len, theta),
    MATLAB's defaults when left out. The driver calls fspecial(type) with the defaults only.
    Returns a float64 2-D correlation kernel: average (3, 3), disk (11, 11), gaussian (3, 3),
    laplacian (3, 3), log (5, 5), motion (1, 9), prewitt (3, 3), sobel (3, 3), unsharp (3, 3).
    """
    raise NotImplementedError


def imgradient(A, method="sobel"):
    """MATLAB's `[Gmag, Gdir] = imgradient(A, method)` (handout: The functions, imgradient)
    -> gradient_mag.npy, gradient_dir.npy.

    A: float64 (H, W). Gy = imfilter(A, hy, "replicate"), Gx = imfilter(A, hy.T, "replicate")
    with hy = [[-1, -2, -1], [0, 0, 0], [1, 2, 1]] (sobel; prewitt: 1s for the 2s).
    Returns the tuple (magnitude, direction), each float64 (H, W): sqrt(Gx^2 + Gy^2) and
    atan2(-Gy, Gx) in DEGREES, counter-clockwise with y up, in (-180, 180].
    """
    raise NotImplementedError


def edge(A, method="sobel"):
    """MATLAB's `[BW, thresh] = edge(A, method)` with the method's defaults (handout: The
    functions, edge) -> edge_<method>.png and that method's entry of edge_thresholds.json.

    A: float64 (H, W); method: "sobel", "prewitt", "roberts", "log", "zerocross" or "canny".
    Returns the tuple (edge map, threshold): the map a bool (H, W) array (True = edge), the
    threshold the one number edge used (sobel/prewitt/roberts: sqrt(cutoff); log/zerocross:
    the zero-crossing threshold), for canny the list [low, high].
    """
    raise NotImplementedError
