"""Assignment 7 starter: oil-paint relief (Hertzmann, "Fast Paint Texture", NPAR 2002).

Fill in the three functions below (numpy + Pillow only). The driver calls them on a photo and
writes the files the grader reads:

    npar-grade a7 --python my_module.py                          # every fixture photo, graded
    python -m npar_toolkit.drive a7 my_module.py PHOTO OUTDIR    # the files of one photo

Conventions (README "Conventions"): x = column, y = row, origin top-left, pixel (r, c) has its
centre at (c + 0.5, r + 0.5); 3-D vectors have x right, y DOWN, z towards the viewer.
"""

import numpy as np


def height_field(strokes, height_map, opacity_map, shape, height_scale=1.0):
    """The paint height field of the strokes (README "The algorithm", steps 1-3; Sec. 3, Eq. 1).

    strokes:     list of dicts, strokes.json's "strokes" in paint order; each has
                 "endpoints" [[x0, y0], [x1, y1]] (pixels, x = column), "radius" (pixels),
                 "centre" and "colour" (not needed here).
    height_map:  (32, 64) float64 in [0, 1], the brush's height h (height_map.png / 255);
                 columns = u along the stroke (column 0 at the stroke's start), rows = v across.
    opacity_map: (32, 64) float64 in [0, 1], the brush's opacity a (opacity_map.png / 255).
    shape:       (H, W), the photo's size in (rows, columns).
    height_scale: paint height in px of a height-map value of 1 (params.json, default 1).

    For each stroke in order and each pixel centre p in its rectangle (-r <= t <= L + r,
    |w| <= r): sample h, a bilinearly at column s*(64 - 1), row q*(32 - 1) with
    s = (t + r) / (L + 2r), q = (w + r) / (2r); then H <- a*(height_scale*h) + (1 - a)*H,
    starting from H = 0.

    Returns the height field H: (H, W) float array (float64 or float32)  -> height.npy
    """
    raise NotImplementedError


def normals(height):
    """Unit normals of the height-field mesh (README step 4; Sec. 4).

    height: (H, W) float64, your height field (as saved in height.npy).

    The normal of a vertex is the sum of the normals of its four adjacent quads (cross products
    of their diagonals), border replicated: N = normalize(-Gx/8, -Gy/8, 1) with the Sobel
    gradients Gx, Gy of Assignment 1 (imgradientxy(H, 'sobel'), 'replicate'). A ramp H = k*x
    gives (-k, 0, 1) / sqrt(1 + k^2). Axes: x right, y down, z towards the viewer.

    Returns (H, W, 3) float array of unit vectors, channels last  -> normals.npy
    """
    raise NotImplementedError


def relief(painting, normals, light, ambient=0.25, diffuse=0.9, specular=0.3, shininess=20.0):
    """The painting shaded by Phong's model with the normals as a bump map (README step 5).

    painting:  (H, W, 3) float64 in [0, 1], the colour C (painting.png / 255).
    normals:   (H, W, 3) float64, unit normals (yours from normals.npy, normalised).
    light:     (3,) float64, direction TOWARDS the light, not necessarily unit
               (params.json, default (-1, -1, 2): upper left; y down).
    ambient, diffuse, specular, shininess: ka, kd, ks, n (params.json).

    With L = light / |light|, V = (0, 0, 1), R = 2(N.L)N - L:
    I = ka*C + kd*max(0, N.L)*C + ks*max(0, R.V)^n, the white highlight added to each channel
    only where N.L > 0, clamped to [0, 1].

    Returns (H, W, 3) float array in [0, 1] (or uint8 0..255)  -> relief.png
    """
    raise NotImplementedError
