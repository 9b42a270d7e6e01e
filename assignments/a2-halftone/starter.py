"""Assignment 2 starter: halftoning by recursive density subdivision (Ahmed, NPAR 2014).

Fill in every function below (numpy and Pillow only), then run

    npar-grade a2 --python starter.py                              # every fixture photo, graded
    python -m npar_toolkit.drive a2 starter.py PHOTO OUTDIR        # the files of one photo

The driver (assignments/a2-halftone/driver.py) calls these functions and writes regions.npy,
points.npy, tour.npy and the five PNGs. Conventions (README): x = column, y = row, origin at the
top-left corner, pixel (r, c) covers [c, c+1) x [r, r+1); points are (x, y); density = 1 - gray.
Images are (H, W): floats on 0..1 (1 = white paper, 0 = black ink), uint8 or bool (True = white).
"""

import numpy as np
from PIL import Image, ImageDraw  # noqa: F401 - you may draw with Pillow


def subdivide(gray, depth):
    """The subdivision (README "The subdivision", paper Sec. 3) -> regions.npy.

    gray: float64 (H, W) in [0, 1], the course's gray of the photo; the ink is the density
        rho = 1 - gray.
    depth: int, the number of rounds (params.json "depth", default 12).

    Returns float64 (N, 4), N = 2**depth, rows [x0, y0, x1, y1] in pixels: start from the whole
    image [0, 0, W, H]; every round cuts each region across its longer side (a square by a
    vertical line x = const) where the two halves hold equal ink, found in the cumulative table
    S (H+1, W+1) and solved sub-pixel inside the column (or row); a region without ink is cut at
    its midpoint. Depth-first order: rows 2k and 2k+1 are the two halves of one parent (left or
    top half first), and so on up.
    """
    raise NotImplementedError


def centres(regions):
    """The region centres (README "The styles", dots) -> points.npy.

    regions: float64 (N, 4), rows [x0, y0, x1, y1] (your subdivide's).

    Returns float64 (N, 2), rows (x, y) = ((x0 + x1) / 2, (y0 + y1) / 2), in the same order.
    """
    raise NotImplementedError


def tour(points):
    """A short closed travelling-salesperson tour (README "The tour") -> tour.npy.

    points: float64 (N, 2), rows (x, y) (your centres').

    Returns int64 (N,): a permutation of 0..N-1, the order the points are visited in (the tour
    closes from the last back to the first). Shorter is better: a greedy or space-filling-curve
    tour, then 2-opt and Or-opt moves over a few nearest neighbours.
    """
    raise NotImplementedError


def render_dots(points, shape, dot_radius):
    """The `dots` style -> dots.png.

    points: float64 (N, 2), rows (x, y); shape: (H, W) of the photo; dot_radius: float px
    (params.json, default 1.0).

    Returns the (H, W) image, black ink on white, antialiased: a filled disk of radius
    dot_radius at every point.
    """
    raise NotImplementedError


def render_edges(regions, shape, line_width):
    """The `edges` style -> edges.png.

    regions: float64 (N, 4), rows [x0, y0, x1, y1]; shape: (H, W); line_width: float px
    (default 0.5).

    Returns the (H, W) image: the outline of every region, lines line_width px wide,
    antialiased, black on white.
    """
    raise NotImplementedError


def render_tiles(regions, shape, line_width, inset):
    """The `tiles` style -> tiles.png.

    regions: float64 (N, 4); shape: (H, W); line_width, inset: float px (defaults 0.5, 0.5).

    Returns the (H, W) image: each region's left edge (x = x0) and bottom edge (y = y1),
    shortened by inset px at both ends; an edge no longer than 2 * inset is left out.
    """
    raise NotImplementedError


def render_loops(regions, shape, line_width, inset):
    """The `loops` style -> loops.png.

    regions: float64 (N, 4), depth-first (rows 2k, 2k+1 are siblings); shape: (H, W);
    line_width, inset: float px.

    Returns the (H, W) image: for every sibling pair a closed loop around the cut between them:
    each sibling's edge on the cut moved inset px into that sibling and shortened by inset at
    both ends, closed by the two short segments across the cut (a vertical cut x = c from y0 to
    y1 gives the rectangle [c - inset, c + inset] x [y0 + inset, y1 - inset]); a cut no longer
    than 2 * inset is left out.
    """
    raise NotImplementedError


def render_path(points, order, shape, line_width):
    """The `path` style -> path.png.

    points: float64 (N, 2), rows (x, y); order: int64 (N,), a permutation of 0..N-1 (your
    tour's); shape: (H, W); line_width: float px.

    Returns the (H, W) image: the closed polyline points[order[0]], points[order[1]], ...,
    back to points[order[0]], line_width px wide, antialiased, black on white.
    """
    raise NotImplementedError
