"""A8 starter: pixel art by SLIC superpixels and annealed palettes (Gerstner et al., NPAR 2012).

Fill in the four functions below (numpy and Pillow only), then run them on every fixture photo
and grade the files they give:

    npar-grade a8 --python my_module.py
    python -m npar_toolkit.drive a8 my_module.py PHOTO OUTDIR     # one photo's files

The driver (assignments/a8-pixelart/driver.py) calls them for each setting of params.json
(22 x 32 with 8 colours, then 11 x 16 with 6 colours), writes superpixels.npy, palette.npy,
pixelart.png (and pixelart_x8.png, params.json itself), the second setting's files with
`_11x16` before the extension. See the handout's "What you write".
"""

import numpy as np


def rgb2lab(rgb):
    """The photo in CIELAB, D65 (handout: Conventions).

    rgb: float64 array (H, W, 3), sRGB in [0, 1] (the PNG's values / 255).
    Returns a float array (H, W, 3): L* in [0, 100], a* and b* roughly in [-128, 128], what
    `skimage.color.rgb2lab(rgb)` gives (sRGB gamma decoded, linear RGB -> XYZ, divided by the
    D65 white (0.95047, 1, 1.08883), then CIELAB's cube-root law).
    Computes no file itself: pixelate works on its result (when it fails, the driver uses its
    own CIELAB so that pixelate is still graded).
    """
    raise NotImplementedError


def pixelate(lab, width, height, colors, m=45.0, alpha=0.7, t_final=1.0, epsilon_palette=1.0,
             epsilon_cluster=1.6, perturbation=0.8, smooth_position=0.4, sigma_color=0.87,
             sigma_position=0.87, max_iterations=1000):
    """Algorithm 1 of the paper (handout: The algorithm, §4.1-§4.4): superpixels and palette
    refined together, from T = 1.1 T_c down to T_f.

    lab: float64 array (H, W, 3), the photo in CIELAB (what rgb2lab gives).
    width, height: int, the pixel art's size w x h (N = w * h superpixels,
        s = row * width + col).
    colors: int, K, the most palette colours.
    m .. max_iterations: the handout's constants (Eq. 1's m, alpha, T_f, epsilon_palette,
        epsilon_cluster, delta = perturbation, the position smoothing 0.4, sigma_c, sigma_p,
        the iteration cap), the photo's params.json values.

    Returns the tuple (superpixels, palette, drawn):
      superpixels: int array (H, W), for every input pixel the superpixel s it ended in
          -> superpixels.npy;
      palette: float64 array (k, 3), the final palette in CIELAB *before* the post-process,
          1 <= k <= colors (fewer than K rows when fewer clusters split; do not pad);
      drawn: int array (height, width), for every output pixel s the row of `palette` of
          highest P(c_k | p_s) it is drawn with.
    """
    raise NotImplementedError


def postprocess(palette, saturation):
    """The post-process (handout: Post-process): a* and b* multiplied by beta = saturation,
    CIELAB (D65) converted to 8-bit sRGB, clipping to the gamut.

    palette: float64 array (k, 3), CIELAB (pixelate's palette).
    saturation: float, beta (1.1).
    Returns a uint8 array (k, 3), the same rows in the same order -> palette.npy.
    """
    raise NotImplementedError


def pixelart(drawn, palette):
    """The pixel art (handout: Post-process, "output pixel s gets its palette colour").

    drawn: int array (height, width), palette indices (pixelate's drawn).
    palette: uint8 array (k, 3), 8-bit sRGB (postprocess's result).
    Returns a uint8 array (height, width, 3) -> pixelart.png (the driver writes
    pixelart_x8.png from it, each pixel an 8 x 8 block).
    """
    raise NotImplementedError
