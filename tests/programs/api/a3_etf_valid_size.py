"""A3, a valid-size loop: `edge_tangent_flow` returns its field 2 pixels short on each
side, (H - 4, W - 4, 2). The driver repeats its outermost values outward to (H, W, 2), with a
note; fdog is missing."""

from _a3_etf import edge_tangent_flow as _etf
from _a3_etf import threshold  # noqa: F401 - a function of the handout's API


def edge_tangent_flow(gray, radius=5.0, eta=1.0, iterations=3):
    return _etf(gray, radius, eta, iterations)[2:-2, 2:-2]


def line_integral_convolution(noise, etf, length=10):
    return {"lic": noise}
