"""A3, a layout mistake: `edge_tangent_flow` returns its field channels first, (2, H, W).
The driver writes and uses it channels last, with a note; fdog is missing (threshold gets
no H)."""

import numpy as np

from _a3_etf import edge_tangent_flow as _etf
from _a3_etf import threshold  # noqa: F401 - a function of the handout's API


def edge_tangent_flow(gray, radius=5.0, eta=1.0, iterations=3):
    return np.moveaxis(_etf(gray, radius, eta, iterations), -1, 0)


def line_integral_convolution(noise, etf, length=10):
    return {"lic": noise}
