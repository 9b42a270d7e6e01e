"""A8 driver: calls the handout's functions ("What you write") on one photo and writes the files
of "What you submit" for both settings of params.json (the primary one, plain names, and every
setting of `also`, names with `_<w>x<h>`). Run by `npar-grade a8 --python my_module.py` or
`python -m npar_toolkit.drive a8 my_module.py PHOTO OUTDIR` (see `npar_toolkit/drive.py`).

    rgb2lab(rgb)                                   -> lab            (feeds pixelate)
    pixelate(lab, width, height, colors, m=..., ...) -> (superpixels, palette, drawn)
                                                                     superpixels.npy
    postprocess(palette, saturation)               -> palette8       palette.npy
    pixelart(drawn, palette8)                      -> art            pixelart.png
    (the driver)                                   art enlarged 8x   pixelart_x8.png
    (the driver)                                   every value used  params.json

One mistake costs one check: when `rgb2lab` fails, `pixelate` gets the driver's own CIELAB
(D65, what the handout's Conventions name); when `postprocess` fails, `pixelart` gets the
driver's own post-process of the student's palette (a*, b* x beta, 8-bit sRGB clipped),
written as palette.npy, its stand-in (marked in the record: the palette's checks are lost, the
checks of pixelart.png that read it are graded). Only
`pixelate` has no stand-in: when it fails, `postprocess` and `pixelart` are reported as not run.
The driver tolerates (and notes): `rgb2lab` returning the channels first (the tuple
(L, a, b), or (3, H, W)), `drawn` as a flat array of N = width * height indices in
superpixel order, superpixel labels held as whole-number floats, a post-processed palette as
floats on 0..1 or whole numbers on 0..255. A transposed `drawn` or `superpixels` is noted, never
swapped (the size check of the grader names a transposed image).
"""

DEFAULTS = {
    "width": 22,
    "height": 32,
    "colors": 8,
    "also": [{"width": 11, "height": 16, "colors": 6}],
    "m": 45.0,
    "alpha": 0.7,
    "t_final": 1.0,
    "epsilon_palette": 1.0,
    "epsilon_cluster": 1.6,
    "perturbation": 0.8,
    "smooth_position": 0.4,
    "sigma_color": 0.87,
    "sigma_position": 0.87,
    "saturation": 1.1,
    "max_iterations": 1000,
}
# The keyword arguments of pixelate (every constant of Algorithm 1 but the post-process's beta).
CONSTANTS = ["m", "alpha", "t_final", "epsilon_palette", "epsilon_cluster", "perturbation",
             "smooth_position", "sigma_color", "sigma_position", "max_iterations"]
PREVIEW = 8
# sRGB (D65) linear RGB -> XYZ, and the D65 white point scikit-image's rgb2lab uses.
RGB_TO_XYZ = [[0.412453, 0.357580, 0.180423],
              [0.212671, 0.715160, 0.072169],
              [0.019334, 0.119193, 0.950227]]
WHITE = [0.95047, 1.0, 1.08883]


def _rgb2lab(np, rgb):
    """The driver's CIELAB (D65) of sRGB in [0, 1], (..., 3): the stand-in for rgb2lab."""
    rgb = np.asarray(rgb, dtype=np.float64)
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    xyz = linear @ np.asarray(RGB_TO_XYZ).T / np.asarray(WHITE)
    e = (6.0 / 29.0) ** 3
    f = np.where(xyz > e, np.cbrt(xyz), xyz / (3 * (6.0 / 29.0) ** 2) + 4.0 / 29.0)
    return np.stack([116.0 * f[..., 1] - 16.0, 500.0 * (f[..., 0] - f[..., 1]),
                     200.0 * (f[..., 1] - f[..., 2])], axis=-1)


def _postprocess(np, palette, saturation):
    """The driver's post-process: a*, b* x saturation, CIELAB -> 8-bit sRGB, clipped."""
    lab = np.asarray(palette, dtype=np.float64) * [1.0, saturation, saturation]
    fy = (lab[:, 0] + 16.0) / 116.0
    f = np.stack([fy + lab[:, 1] / 500.0, fy, fy - lab[:, 2] / 200.0], axis=-1)
    d = 6.0 / 29.0
    xyz = np.where(f > d, f ** 3, 3 * d * d * (f - 4.0 / 29.0)) * np.asarray(WHITE)
    linear = np.clip(xyz @ np.linalg.inv(np.asarray(RGB_TO_XYZ)).T, 0.0, 1.0)
    srgb = np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * linear ** (1 / 2.4) - 0.055)
    return np.clip(np.rint(srgb * 255.0), 0, 255).astype(np.uint8)


def _numeric(np, value):
    """`value` as a numeric ndarray, or None."""
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):
        return None
    if array.dtype == object or not (np.issubdtype(array.dtype, np.number)
                                     or array.dtype == np.bool_):
        return None
    return array


def _whole(np, array):
    """Whether every value of a numeric array is a finite whole number."""
    if np.issubdtype(array.dtype, np.integer) or array.dtype == np.bool_:
        return True
    return bool(np.all(np.isfinite(array)) and np.all(array == np.rint(array)))


def _describe(np, value):
    array = _numeric(np, value)
    if array is None:
        return type(value).__name__
    return f"{type(value).__name__} of shape {array.shape} ({array.dtype})"


def _lab(d):
    """The photo in CIELAB: the student's rgb2lab, else the driver's (noted)."""
    np = d.np
    rgb = d.rgb()
    value = d.call("rgb2lab", rgb.copy(), files=[])
    if d.ok(value):
        lab = _numeric(np, value)
        h, w = rgb.shape[:2]
        if lab is not None and lab.shape == (3, h, w) and 3 not in (h, w):
            # Unambiguous: the channels first, as the tuple (L, a, b) gives them.
            returned = ("the tuple (L, a, b)" if isinstance(value, (tuple, list))
                        else f"an array of shape {lab.shape}")
            d.note("superpixels.npy", f"a8.rgb2lab returned {returned}, channels first; the "
                   f"handout asks for (H, W, 3): pixelate was given it channels last.")
            lab = np.moveaxis(lab, 0, -1)
        if lab is None or lab.shape != rgb.shape:
            d.fail("rgb2lab", f"returned {_describe(np, value)}; the handout asks for a float "
                   f"array of the photo's shape {rgb.shape} (H, W, 3)")
        elif not np.all(np.isfinite(lab)):
            d.fail("rgb2lab", "returned NaN or infinite values")
        else:
            return lab.astype(np.float64), True
    return _rgb2lab(np, rgb), False


def _setting(d, lab, own_lab, width, height, colors, suffix, params):
    """One setting: pixelate, postprocess, pixelart; the files with `suffix`."""
    np = d.np
    sp_name, pal_name = f"superpixels{suffix}.npy", f"palette{suffix}.npy"
    art_name, x8_name = f"pixelart{suffix}.png", f"pixelart{suffix}_x{PREVIEW}.png"
    n = width * height
    rows, cols = lab.shape[:2]
    kwargs = {k: params[k] for k in CONSTANTS}
    value = d.call("pixelate", lab.copy(), width, height, colors, files=[sp_name], **kwargs)
    if d.ok(value) and not (isinstance(value, (tuple, list)) and len(value) == 3):
        d.fail("pixelate", f"returned {_describe(np, value)} for {width}x{height}; the handout "
               "asks for the tuple (superpixels, palette, drawn)", [sp_name])
        value = None
    if not d.ok(value) or value is None:
        d.blocked("postprocess", "pixelate", [pal_name])
        d.blocked("pixelart", "pixelate", [art_name, x8_name])
        return
    superpixels, palette, drawn = value
    if not own_lab:
        d.note(sp_name, "a8.rgb2lab gave no usable result: pixelate ran on the driver's "
               "CIELAB (D65).")

    # superpixels.npy: (H, W) labels s = row * width + col.
    labels = _numeric(np, superpixels)
    if labels is None or labels.ndim != 2 or not _whole(np, labels):
        d.fail("pixelate", f"returned superpixels as {_describe(np, superpixels)}; the handout "
               f"asks for an (H, W) = {(rows, cols)} integer array", [sp_name])
    else:
        if labels.shape == (cols, rows) and rows != cols:
            d.note(sp_name, f"superpixels has shape {labels.shape}, the photo transposed; the "
                   f"handout asks for (H, W) = {(rows, cols)}.")
        if labels.size and (labels.min() < 0 or labels.max() >= n):
            d.note(sp_name, f"superpixels holds labels outside 0..{n - 1} (N = {width} x "
                   f"{height} superpixels, s = row * {width} + col).")
        big = labels.size and (labels.min() < -2**31 or labels.max() >= 2**31)
        d.save_npy(sp_name, labels, "pixelate", dtype="int64" if big else "int32", ndim=2)

    # The palette (Lab, before the post-process) and the colour each superpixel is drawn with.
    lab_palette = _numeric(np, palette)
    if (lab_palette is None or lab_palette.ndim != 2 or lab_palette.shape[1:] != (3,)
            or lab_palette.shape[0] < 1 or not np.all(np.isfinite(lab_palette))):
        nan = lab_palette is not None and not np.all(np.isfinite(lab_palette))
        d.fail("pixelate", f"returned the palette as {_describe(np, palette)}"
               f"{' holding NaN or infinite values' if nan else ''}; the handout asks for a "
               f"(k, 3) float array of CIELAB colours, 1 <= k <= {colors}",
               [pal_name, art_name, x8_name])
        d.blocked("postprocess", "pixelate", [pal_name], "it returned no usable palette")
        d.blocked("pixelart", "pixelate", [art_name, x8_name], "it returned no usable palette")
        return
    lab_palette = lab_palette.astype(np.float64)
    k = lab_palette.shape[0]
    index = _numeric(np, drawn)
    problem = None
    if index is None or not _whole(np, index):
        problem = "the handout asks for integer palette indices"
    elif index.shape == (n,) or (index.size == n and index.ndim == 2 and 1 in index.shape):
        index = index.reshape(height, width)
        d.note(art_name, f"pixelate returned drawn as a flat array of N = {n}; the driver read "
               f"it in superpixel order s = row * {width} + col as ({height}, {width}).")
    elif index.shape == (width, height) and width != height:
        d.note(art_name, f"drawn has shape {index.shape}; the handout asks for (height, width) "
               f"= {(height, width)}: the pixel art comes out transposed.")
    elif index.shape != (height, width):
        problem = f"the handout asks for shape (height, width) = {(height, width)}"
    if problem is None and index.size and (index.min() < 0 or index.max() >= k):
        problem = f"its indices must lie in 0..{k - 1} (the rows of the palette)"
    if problem is not None:
        d.fail("pixelate", f"returned drawn as {_describe(np, drawn)}: {problem}",
               [art_name, x8_name])
        index = None
    else:
        index = index.astype(np.int64)

    # palette.npy: the post-process.
    value = d.call("postprocess", lab_palette.copy(), float(params["saturation"]),
                   files=[pal_name])
    palette8 = None
    if d.ok(value):
        colours = _numeric(np, value)
        if colours is None or colours.shape != (k, 3):
            d.fail("postprocess", f"returned {_describe(np, value)} for a palette of {k} "
                   f"colours; the handout asks for a ({k}, 3) uint8 array", [pal_name])
        elif colours.dtype == np.uint8:
            palette8 = colours
        elif not np.all(np.isfinite(colours)) or colours.min() < 0 or colours.max() > 255:
            d.fail("postprocess", "returned values outside 0..255 (or NaN); the handout asks "
                   "for 8-bit sRGB (uint8)", [pal_name])
        elif _whole(np, colours) and colours.max() > 1:
            palette8 = colours.astype(np.uint8)
            d.note(pal_name, f"a8.postprocess returned {colours.dtype} whole numbers; the "
                   "driver stored them as uint8.")
        elif colours.max() <= 1.0:
            palette8 = np.rint(colours * 255.0).astype(np.uint8)
            d.note(pal_name, "a8.postprocess returned floats on 0..1; the driver multiplied "
                   "them by 255 and rounded (the handout asks for uint8 on 0..255).")
        else:
            d.fail("postprocess", f"returned {colours.dtype} values that are not whole numbers "
                   "on 0..255; the handout asks for 8-bit sRGB (uint8)", [pal_name])
    if palette8 is not None:
        d.save_npy(pal_name, palette8, "postprocess", dtype="uint8", ndim=2)

    # pixelart.png and its enlargement.
    if index is None:
        d.blocked("pixelart", "pixelate", [art_name, x8_name], "it returned no usable drawn")
        return
    if palette8 is None:
        # Written as palette.npy, the driver's stand-in: the palette's own checks are lost, the
        # checks of pixelart.png that read the palette are graded against it.
        palette8 = _postprocess(np, lab_palette, float(params["saturation"]))
        d.stand_in(pal_name, palette8, "postprocess", "uint8", "")
        d.note(art_name, "a8.postprocess failed: pixelart got the driver's post-process of "
               f"your palette (written as {pal_name}, its stand-in).")
    value = d.call("pixelart", index.copy(), palette8.copy(), files=[art_name, x8_name])
    if d.save_png(art_name, value, "pixelart", mode="RGB"):
        from PIL import Image

        with Image.open(f"{d.outdir}/{art_name}") as img:
            art = np.asarray(img.convert("RGB"))
        big = np.repeat(np.repeat(art, PREVIEW, axis=0), PREVIEW, axis=1)
        d.save_png(x8_name, big, "pixelart", mode="RGB")
        d.note(x8_name, f"written by the driver: {art_name} enlarged {PREVIEW} times "
               "(nearest neighbour).")


def _int(value, default):
    try:
        return int(value)
    except (TypeError, ValueError):
        return default


def drive(d):
    params = dict(DEFAULTS)
    params.update(d.params)
    settings = [(_int(params["width"], 22), _int(params["height"], 32),
                 _int(params["colors"], 8), "")]
    also = params["also"] if isinstance(params["also"], list) else []
    for extra in also:
        if isinstance(extra, dict):
            w, h = _int(extra.get("width"), 0), _int(extra.get("height"), 0)
            settings.append((w, h, _int(extra.get("colors"), 0), f"_{w}x{h}"))
    lab, own = _lab(d)
    for width, height, colors, suffix in settings:
        _setting(d, lab, own, width, height, colors, suffix, params)
    d.save_json("params.json", {"format": "npar-params", "version": 1, "assignment": "a8",
                                "parameters": params}, "pixelate")
