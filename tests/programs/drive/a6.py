"""A6 driver test module (tests/programs/drive): `render` is correct (the handout's PIL recipe);
`place_strokes` makes a deliberate mistake: its strokes lie on the grid with the photo's colour at
their centres, but all horizontal and of one length (no gradient, no clipping, no jitter, grid
order), so the schema, colour and painting-from-strokes checks pass and direction, clipping and
order do not. The helpers are left undefined."""
import numpy as np
from PIL import Image, ImageDraw


def place_strokes(rgb, spacing=3, radius_min=1.5, **parameters):
    h, w = rgb.shape[:2]
    strokes = []
    for r in range(spacing // 2, h, spacing):
        for c in range(spacing // 2, w, spacing):
            x, y = c + 0.5, r + 0.5
            strokes.append({"centre": [x, y], "endpoints": [[x - 2.0, y], [x + 2.0, y]],
                            "radius": radius_min, "colour": [float(v) for v in rgb[r, c]]})
    return strokes


def render(strokes, shape):
    h, w = shape
    big = Image.new("RGB", (4 * w, 4 * h), "white")
    d = ImageDraw.Draw(big)
    for s in strokes:
        (x1, y1), (x2, y2) = s["endpoints"]
        c = tuple(round(255 * v) for v in s["colour"])
        r = 4 * s["radius"]
        d.line([(4 * x1, 4 * y1), (4 * x2, 4 * y2)], fill=c, width=round(2 * r))
        for x, y in ((x1, y1), (x2, y2)):
            d.ellipse([4 * x - r, 4 * y - r, 4 * x + r, 4 * y + r], fill=c)
    return big.resize((w, h), Image.BOX)
