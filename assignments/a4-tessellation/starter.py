"""Assignment 4 starter: tessellation by growing curves (Li & Mould, NPAR 2011).

Write the three functions below (the handout's "What you write"); numpy and Pillow are all you
need. The course's driver calls them on each photo and writes the files the grader reads:

    python -m npar_toolkit.drive a4 my_module.py fixtures/inputs/astronaut.png a4/astronaut
    npar-grade a4 --python my_module.py

Conventions (the handout's): x = column, y = row, origin at the top-left corner; pixel (r, c)
covers [c, c+1) x [r, r+1); seeds are (x, y); the flow stores [..., 0] = x, [..., 1] = y.
You may add helper functions; the driver calls only these three.
"""

import numpy as np  # noqa: F401  (you will need it)


def trace_curves(etf, seeds, field="etf", step=1.0, max_steps=500, charge_scale=5e-4):
    """Grows the curves from every seed, in order (handout: "The algorithm").

    etf: (H, W, 2) float64 edge tangent flow, the handed-out etf.npy read into float64:
        [..., 0] = x, [..., 1] = y, unit length or zero where undefined. Both fields use it
        for the start direction at a seed; the "etf" field follows it.
    seeds: (N, 2) float64 seeds (x, y) in px (seeds.npy), grown in this order; seed i's
        pixel is (floor(y), floor(x)).
    field: "etf" (follow the flow, its sign aligned with the current direction) or
        "lorentz" (turn by the charge q(t) = sigma_i * charge_scale * (500 - t)**0.8, with
        sigma_i = +1 for even i and -1 for odd i, t = 0, 1, ...; B = (0, 0, -1)).
    step: the step length h in px (1.0).
    max_steps: steps of each half-curve, forward then backward (500).
    charge_scale: s of the Lorentz charge, in 1/px (5e-4; unused for "etf").

    Returns the curve map: (H, W) bool, True on curve pixels (the driver writes it as
    curves_<field>.png, 255 on curves, 0 elsewhere).
    """
    raise NotImplementedError


def label_regions(curves):
    """The tiles: 4-connected components of the pixels not on a curve (handout: "Regions").

    curves: (H, W) bool, True on curve pixels (your curves, as the driver wrote them).

    Returns (H, W) integer labels (int32; int64 accepted): the regions numbered 0..K-1 (any
    numbering), -1 on curve pixels. Neighbours are up, down, left and right only: an
    8-connected fill leaks through every diagonal step of a curve. The driver writes it as
    labels_<field>.npy.
    """
    raise NotImplementedError


def mosaic(rgb, labels):
    """The stained-glass mosaic (handout: "Mosaic").

    rgb: (H, W, 3) float64, the photo's R, G, B in [0, 1].
    labels: (H, W) int32 region ids 0..K-1, -1 on curve pixels (your labels).

    Returns (H, W, 3) float64 in [0, 1]: every pixel of region k the mean of rgb over that
    region's pixels, each channel separately; curve pixels black (0). The driver writes it as
    mosaic_<field>.png, round(255 * value) (uint8 is accepted as it is).
    """
    raise NotImplementedError
