"""A3, an optional LIC that hangs: `line_integral_convolution` never returns. Its file
(etf_lic.png) is graded by no check, so the kill is said once on the photo's first check that
is not passed; fdog is missing (its own checks say so)."""

from _a3_etf import edge_tangent_flow, threshold  # noqa: F401 - the handout's API


def line_integral_convolution(noise, etf, length=10):
    while True:
        pass
