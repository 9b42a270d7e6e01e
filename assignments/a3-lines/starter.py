"""Assignment 3 — coherent line drawing (Kang, Lee, Chui, NPAR 2007): your functions.

Fill in the functions below (numpy and Pillow only; helper functions and modules of your own are
fine, e.g. your Assignment 1 `utils.py` for the Sobel gradient). The course's driver calls them
on a photo and writes the files the grader reads:

    npar-grade a3 --python starter.py                               # every fixture photo, graded
    python -m npar_toolkit.drive a3 starter.py PHOTO.png OUTDIR     # the files of one photo

Conventions (the handout's): gray is float64 (H, W) on [0, 1]; x = column, y = row (down);
vector fields store [..., 0] = x and [..., 1] = y; pixel (r, c) is the point (x, y) = (c, r).
Every parameter is passed by the driver from the photo's params.json (the defaults below are the
handout's). Do not modify the arrays you are given in place if you need them unchanged later.
"""

import numpy as np


def edge_tangent_flow(gray, radius=5.0, eta=1.0, iterations=3):
    """The edge tangent flow of a gray photo (handout Sec. 1; paper Sec. 2, Eqs. 1-5).

    gray: float64 (H, W) on [0, 1], the course's gray of the photo.
    radius: r of w_s in px (Eq. 2: neighbours y with ||x - y|| < r, strict, inside the image).
    eta: the steepness η of w_m (Eq. 3).
    iterations: refinement passes of Eq. 1, each computed from the previous pass's field.

    Returns float (H, W, 2): unit tangents [x, y] (writes etf.npy). Start from the Sobel
    gradient rotated by 90°, t⁰ = (−g_y, g_x) / ||g|| (zero where ||g|| <= 1e-12), with
    ĝ = ||g|| / max ||g||; each pass sums φ · t(y) · w_s · w_m · w_d over the disk and
    normalises (a zero sum stays the zero vector).
    """
    raise NotImplementedError


def fdog(gray, etf, sigma_m=3.0, sigma_c=1.0, rho=0.99, tau=0.99, iterations=1):
    """The flow-based difference of Gaussians H (handout Sec. 2, steps 1, 2 and 4; Eqs. 6-9).

    gray: float64 (H, W) on [0, 1].
    etf: float64 (H, W, 2), the flow [x, y] (yours from edge_tangent_flow).
    sigma_m: σ_m in px, the Gaussian along the flow curve (Eq. 7), S = ceil(3 σ_m) unit steps.
    sigma_c: σ_c in px, the DoG across the flow (Eq. 8), σ_s = 1.6 σ_c, T = ceil(3 σ_s).
    rho: ρ, the weight of the surround Gaussian (Eq. 8).
    tau: τ of Eq. 10, needed only when iterations > 1 (the lines of each pass are pasted onto
        the photo, I <- min(I_original, H̃), before the next pass; Sec. 3.2).
    iterations: FDoG passes (1 = no iteration).

    Returns float (H, W): the response H of the last pass, negative on lines (writes
    fdog.npy). F (across the flow, along n = (t_y, −t_x)) and H (along the flow curve) read
    their samples bilinearly, coordinates clamped into the image.
    """
    raise NotImplementedError


def threshold(H, tau=0.99):
    """The line drawing H̃ of Eq. 10 (handout Sec. 2, step 3).

    H: float64 (H, W), the FDoG response (yours from fdog).
    tau: τ of Eq. 10.

    Returns (H, W): 0 (black) where H < 0 and 1 + tanh(H) < τ, white elsewhere (writes
    lines.png). White is 1 (floats or integers), 255 (uint8) or True (bool).
    """
    raise NotImplementedError


def line_integral_convolution(noise, etf, length=10):
    """Optional, not graded: the LIC of `noise` along the flow (handout Sec. 3).

    noise: float64 (H, W), white noise U[0, 1) (the driver's, seeded with params.json "seed").
    etf: float64 (H, W, 2), the flow [x, y] (yours).
    length: unit steps each way along the flow curve (the tracing of fdog's step 2).

    Returns float (H, W) on [0, 1] (writes etf_lic.png): the mean of the noise at the points
    of each pixel's flow curve (bilinear), stretched so that mean ± 2.5 standard deviations map
    to black and white (clamped). Delete this function if you do not want it.
    """
    raise NotImplementedError
