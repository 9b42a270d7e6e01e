"""A6 driver test module (tests/programs/drive): `render` is correct (the handout's PIL recipe);
`place_strokes` makes a deliberate mistake, returning the grid's (x, y) centres instead of
stroke dicts, so the driver reports it as a bad result and `render` paints the fixture's
canonical strokes instead (painting.ssim still passes). The helpers are left undefined."""
import numpy as np
from PIL import Image, ImageDraw


def place_strokes(rgb, spacing=3, **parameters):
    h, w = rgb.shape[:2]
    ys, xs = np.mgrid[spacing // 2:h:spacing, spacing // 2:w:spacing]
    return [(x + 0.5, y + 0.5) for x, y in zip(xs.ravel(), ys.ravel())]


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
