"""Assignment 5 starter: weighted Voronoi stippling and Voronoi mosaics (Secord, NPAR 2002).

Write the five functions below (numpy and Pillow only; helpers of your own are fine). The
course's driver calls them on each fixture photo and writes the files the grader reads:

    npar-grade a5 --python starter.py                                 # every fixture photo, graded
    python -m npar_toolkit.drive a5 starter.py fixtures/inputs/chelsea.png out/chelsea

Conventions (README): points are (x, y) = (column, row) in pixels, origin at the top-left
corner; pixel (r, c) has its centre at (c + 0.5, r + 0.5); gray is float64 on 0..1, the
density is rho = 1 - gray; the colour photo is rgb / 255.
"""

import numpy as np  # noqa: F401  (you will need it)


def density(gray):
    """The density of Secord's Eq. 4 ("Weighted centroids"): rho = 1 - gray.

    gray: float64 (H, W), the course's gray image on 0..1 (white = 1).
    Returns: float64 (H, W), rho >= 0 (black ink = 1, white paper = 0). The driver passes it to
    `lloyd`; any positive scale gives the same centroids.
    """
    raise NotImplementedError


def lloyd(initial_points, rho, max_iterations, epsilon):
    """Lloyd's method on the density ("Lloyd's method", Secord's Algorithm 1).

    initial_points: float64 (N, 2), the handed-out initial sites (x, y) in px.
    rho: float64 (H, W), the density (what `density` returned).
    max_iterations: int (params.json `max_iterations`, default 40).
    epsilon: float, px (params.json `epsilon`, default 0.03).
    Repeat: compute the Voronoi cells of the sites on the raster (each pixel centre to its
    nearest site, "Voronoi cells on the raster"), move every site whose cell has mass
    sum(rho) > 0 to the rho-weighted centroid of its pixel centres (Eq. 4; "The sweep line"
    computes it per run of pixels), and stop when the mean displacement (1/N) sum |C_i - s_i|
    is below epsilon or after max_iterations iterations.
    Returns: float64 (N, 2), the final sites (x, y), in the order of initial_points
    (written as sites.npy).
    """
    raise NotImplementedError


def voronoi_cells(sites, shape):
    """The Voronoi cells on the raster ("Voronoi cells on the raster").

    sites: float64 (N, 2), sites (x, y) in px (what `lloyd` returned).
    shape: (H, W), the photo's size.
    Returns: integer (H, W) array (int32 or int64), at each pixel (r, c) the 0-based index of
    the site nearest to its centre (c + 0.5, r + 0.5); ties may go either way (written as
    cells.npy).
    """
    raise NotImplementedError


def stipple(sites, shape, dot_radius):
    """The stipples ("Drawing"): a black disk of radius dot_radius px at every site on white.

    sites: float64 (N, 2), the final sites (x, y) in px.
    shape: (H, W), the photo's size.
    dot_radius: float, px (params.json `dot_radius`, default 1.0).
    Returns: float64 (H, W) on 0..1 (white = 1, ink = 0), antialiased or not; uint8 0..255 or
    bool (True = white) also accepted (written as stipples.png).
    """
    raise NotImplementedError


def mosaic(rgb, cells):
    """The Voronoi mosaic ("Drawing"): every pixel gets the mean colour of its cell.

    rgb: float64 (H, W, 3), the colour photo on 0..1.
    cells: int64 (H, W), the labels (what `voronoi_cells` returned, as written to cells.npy).
    Returns: float64 (H, W, 3) on 0..1 (uint8 also accepted): at each pixel the mean R, G and B
    of rgb over the pixels with the same label (written as mosaic.png).
    """
    raise NotImplementedError
