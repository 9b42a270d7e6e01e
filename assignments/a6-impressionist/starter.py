"""Assignment 6: impressionist strokes (Litwinowicz, SIGGRAPH 97) — the functions you write.

Run them on one photo:   python -m npar_toolkit.drive a6 starter.py PHOTO OUTDIR
Grade every fixture:     npar-grade a6 --python starter.py

The driver calls `place_strokes` (-> strokes.json) and `render` (-> painting.png); the helpers
`edge_field` and `grow` are a suggested way to structure `place_strokes` (the driver does not
call them). Only numpy and Pillow are needed.
"""

import numpy as np
from PIL import Image, ImageDraw  # noqa: F401  (ImageDraw: see "Drawing the strokes with PIL")


def edge_field(gray, sigma=2.0):
    """The edge field (handout step 1): Gaussian-smooth, then Sobel.

    gray:  float64 (H, W) in [0, 1], the course's gray
           (np.round(rgb8 @ [0.298936021293775, 0.587043074451121, 0.114020904255103]) / 255).
    sigma: px; the kernel is fspecial('gaussian', 2*ceil(2*sigma)+1, sigma) with 'replicate'
           borders (Assignment 1's imfilter); sigma <= 0 skips the smoothing.
    Returns (gx, gy, magnitude), three float64 (H, W) arrays: Sobel Gx (grows to the right),
    Gy (grows downwards), both with 'replicate' borders (Assignment 1's imgradientxy), and
    magnitude = hypot(gx, gy) (Sobel units).
    Suggested helper: the driver does not call it.
    """
    raise NotImplementedError


def grow(magnitude, centre, direction, half_length, edge_threshold=0.5):
    """How far one half of a stroke grows (handout step 5, clipping, Sec. 3.3).

    magnitude:      float64 (H, W), the edge magnitude of edge_field.
    centre:         (x, y) px, the stroke centre (x = column, y = row).
    direction:      (dx, dy), a unit vector in image coordinates (+d or -d).
    half_length:    L / 2, px.
    Walk p_k = centre + k * direction, k = 0, 1, 2, ...; m_k = magnitude of the pixel holding
    p_k (row floor(y), column floor(x)). Stop at k when m_k >= edge_threshold and
    m_{k+1} < m_k, or when p_{k+1} is outside the image; otherwise return half_length once
    k + 1 > half_length.
    Returns the length in px (float in [0, half_length]).
    Suggested helper: the driver does not call it (vectorise it over all strokes if you like).
    """
    raise NotImplementedError


def place_strokes(rgb, spacing=3, length_min=4.0, length_max=10.0, radius_min=1.5,
                  radius_max=2.0, angle_jitter=15.0, colour_jitter=15.0, intensity_jitter=0.15,
                  sigma=2.0, edge_threshold=0.5, seed=1):
    """The strokes of one painting, in paint order (handout steps 1-7) -> strokes.json.

    rgb: float64 (H, W, 3) in [0, 1], the photo. The parameters are the handout's (the driver
         passes the photo's params.json values by these names); angles in degrees, the colour
         jitter in levels of 255, lengths and radii in px.
    1. edge field of the course's gray; 2. centres (c + 0.5, r + 0.5) at every spacing-th row
    and column from spacing // 2; 3. per stroke from np.random.default_rng(seed): L, R, dtheta,
    (delta_r, delta_g, delta_b), s; 4. theta = atan2(-Gy, Gx) + 90 deg + dtheta at the centre
    pixel, d = (cos theta, -sin theta); 5. grow both halves (l1 along +d, l2 along -d, each at
    most L / 2); 6. colour clamp(s * (rgb[floor(y), floor(x)] + delta), 0, 1);
    7. shuffle with the same generator.
    Returns a list of dicts, first painted first, each
        {"centre": [x, y], "endpoints": [[x1, y1], [x2, y2]], "radius": R,
         "colour": [r, g, b]}
    (px; endpoints centre + l1*d and centre - l2*d; colour in [0, 1]), or equivalently a float
    (N, 10) array with the columns cx, cy, x1, y1, x2, y2, radius, r, g, b. The driver adds
    format, version, width and height and writes strokes.json.
    """
    raise NotImplementedError


def render(strokes, shape):
    """The painting of `strokes` (handout step 8, Sec. 3.5) -> painting.png.

    strokes: the list of dicts written to strokes.json, in paint order (see place_strokes).
    shape:   (H, W), the photo's size.
    Each stroke is the segment between its endpoints, 2 * radius wide with round ends, in its
    colour, painted over the earlier ones on a white canvas; antialias (by distance, or the
    4x PIL canvas of "Drawing the strokes with PIL").
    Returns the (H, W, 3) RGB painting: float64 on [0, 1] or uint8, or a PIL RGB image.
    """
    raise NotImplementedError
