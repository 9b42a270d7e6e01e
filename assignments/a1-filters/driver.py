"""A1 driver: calls the handout's functions ("What you write") on one photo and writes the files
of "What you submit". Run by `npar-grade a1 --python utils.py` or
`python -m npar_toolkit.drive a1 utils.py PHOTO OUTDIR` (see `npar_toolkit/drive.py`).

    rgb2gray(rgb)                                   -> gray.npy
    conv2(I, K, shape)                              -> conv2_{full,same,valid}.npy
    imfilter(I, K, boundary[, size=, mode=])        -> imfilter_*.npy (six files)
    fspecial(type)                                  -> fspecial_<type>.npy (nine types)
    imgradient(I, "sobel") -> (mag, dir)            -> gradient_mag.npy, gradient_dir.npy
    edge(I, method) -> (map, threshold)             -> edge_<method>.png (six), edge_thresholds.json

`I` is the student's own gray image; when `rgb2gray` fails (or returns an array that is not
the photo's (H, W) with finite values) the course's gray (the handout's Conventions) is used
instead, so one mistake costs one check. `K` is the photo's kernel (params.json "kernel",
else the handed-out kernel.npy). Normalised, with a note beside the file: gray on 0..255 (divided
by 255), a 1-D motion kernel (saved as one row), an edge map of numbers (nonzero = edge).
Noted, not changed: a result that has the transposed shape, a direction that looks like
radians, a threshold list of the wrong length.
"""

# The handed-out files this driver reads (assignment.toml [fixtures] handout).
HANDOUT = ["kernel.npy"]

BOUNDARIES = [("zero", 0), ("symmetric", "symmetric"), ("replicate", "replicate"),
              ("circular", "circular")]
FSPECIAL = ["average", "disk", "gaussian", "laplacian", "log", "motion", "prewitt", "sobel",
            "unsharp"]
EDGES = ["sobel", "prewitt", "roberts", "log", "zerocross", "canny"]


def _shape(value):
    """The shape of `value` as numpy sees it, or None."""
    import numpy as np

    try:
        return np.shape(value)
    except (TypeError, ValueError):
        return None


def _transposed(d, name, value, expected, by):
    """Notes (never fixes) a result whose shape is `expected` transposed."""
    shape = _shape(value)
    if shape is not None and len(expected) == 2 and expected[0] != expected[1] \
            and tuple(shape) == (expected[1], expected[0]):
        d.note(name, f"{d.assignment}.{by} returned shape {tuple(shape)}, the transposed "
                     f"{tuple(expected)}: rows and columns look swapped (arrays are (H, W) = "
                     "(rows, columns)).")


def _pair(d, value, function, what, files):
    """`value` as a 2-tuple, or None after reporting what was returned."""
    if isinstance(value, (tuple, list)) and len(value) == 2:
        return value[0], value[1]
    got = type(value).__name__
    if isinstance(value, (tuple, list)):
        got = f"a {got} of {len(value)} items"
    d.fail(function, f"returned {got}; the handout asks for the tuple {what}", files)
    return None


def _save(d, name, value, by):
    """`d.save_npy` of a 2-D float64 array, naming a `None` (a forgotten `return`)."""
    if d.ok(value) and value is None:
        d.fail(by, f"returned None for {name} (a missing return?); the handout asks for a "
                   "2-D numpy array", [name])
        return False
    return d.save_npy(name, value, by, ndim=2)


def _kernel(d):
    np = d.np
    k = d.params.get("kernel")
    if k is not None:
        return np.asarray(k, dtype=np.float64)
    return np.asarray(d.read_npy("kernel.npy"), dtype=np.float64)


def drive(d):
    np = d.np
    course = d.gray()
    hw = course.shape
    gray = d.call("rgb2gray", d.rgb8(), files=["gray.npy"])
    _transposed(d, "gray.npy", gray, hw, "rgb2gray")
    if gray is None:
        _save(d, "gray.npy", gray, "rgb2gray")
        gray = course
    elif d.save_npy("gray.npy", gray, "rgb2gray", ndim=2, unit=True):
        gray = np.load(f"{d.outdir}/gray.npy")
        if gray.shape != hw or not np.all(np.isfinite(gray)):
            d.note("gray.npy", f"gray.npy is {gray.shape} (finite: "
                               f"{bool(np.all(np.isfinite(gray)))}), not the photo's {hw} of "
                               "finite values: the other files are computed from the course's "
                               "gray instead.")
            gray = course
    else:
        gray = course
    kernel = _kernel(d)
    kh, kw = kernel.shape
    (h, w) = hw

    for shape, size in [("full", (h + kh - 1, w + kw - 1)), ("same", hw),
                        ("valid", (max(h - kh + 1, 0), max(w - kw + 1, 0)))]:
        name = f"conv2_{shape}.npy"
        value = d.call("conv2", gray.copy(), kernel.copy(), shape, files=[name])
        _transposed(d, name, value, size, "conv2")
        _save(d, name, value, "conv2")
    calls = [(f"imfilter_{word}.npy", (boundary,), {}, hw) for word, boundary in BOUNDARIES]
    calls += [("imfilter_conv.npy", ("symmetric",), {"mode": "conv"}, hw),
              ("imfilter_full.npy", ("replicate",), {"size": "full"},
               (h + kh - 1, w + kw - 1))]
    for name, args, kwargs, size in calls:
        value = d.call("imfilter", gray.copy(), kernel.copy(), *args, files=[name], **kwargs)
        _transposed(d, name, value, size, "imfilter")
        _save(d, name, value, "imfilter")

    for kind in FSPECIAL:
        name = f"fspecial_{kind}.npy"
        value = d.call("fspecial", kind, files=[name])
        if kind == "motion" and d.ok(value) and _shape(value) is not None \
                and len(_shape(value)) == 1:
            d.note(name, f"fspecial('motion') returned a 1-D array of shape {_shape(value)}; "
                         "the driver saved it as one row (1, n), MATLAB's shape.")
            value = np.asarray(value).reshape(1, -1)
        _save(d, name, value, "fspecial")

    files = ["gradient_mag.npy", "gradient_dir.npy"]
    value = d.call("imgradient", gray.copy(), "sobel", files=files)
    pair = _pair(d, value, "imgradient", "(magnitude, direction)", files) if d.ok(value) \
        else None
    if pair is not None:
        mag, direction = pair
        for name, v in zip(files, pair):
            _transposed(d, name, v, hw, "imgradient")
        _save(d, files[0], mag, "imgradient")
        if _save(d, files[1], direction, "imgradient"):
            saved = np.load(f"{d.outdir}/{files[1]}")
            finite = saved[np.isfinite(saved)]
            if finite.size and 1.0 < np.abs(finite).max() <= np.pi + 1e-6:
                d.note(files[1], "imgradient's direction lies within ±π: it looks like "
                                 "radians; the handout asks for degrees.")

    thresholds = {}
    for method in EDGES:
        name = f"edge_{method}.png"
        value = d.call("edge", gray.copy(), method, files=[name, "edge_thresholds.json"])
        if not d.ok(value):
            continue
        pair = _pair(d, value, "edge", f"(edge map, threshold) for {method}",
                     [name, "edge_thresholds.json"])
        if pair is None:
            continue
        edges, threshold = pair
        try:
            edges = np.asarray(edges)
            if edges.dtype != np.bool_:
                if not np.issubdtype(edges.dtype, np.number):
                    raise TypeError(f"{edges.dtype} values")
                d.note(name, f"edge('{method}') returned a {edges.dtype} map; the driver "
                             "saved its nonzero pixels as edges (the handout asks for bool).")
                edges = edges != 0
        except (TypeError, ValueError) as e:
            d.fail("edge", f"returned an edge map for {method} that is not a numeric array "
                   f"({type(pair[0]).__name__}: {e})", [name])
        else:
            _transposed(d, name, edges, hw, "edge")
            d.save_png(name, edges, "edge")
        try:
            values = [float(t) for t in np.atleast_1d(np.asarray(threshold, dtype=float)).ravel()]
            if not values or not all(np.isfinite(values)):
                raise ValueError("not finite")
        except (TypeError, ValueError):
            d.fail("edge", f"returned the threshold {threshold!r} for {method}, not a finite "
                   "number (canny: [low, high])", ["edge_thresholds.json"])
            continue
        wanted = 2 if method == "canny" else 1
        if len(values) != wanted:
            d.note("edge_thresholds.json",
                   f"edge('{method}') returned {len(values)} threshold value(s); the handout "
                   f"asks for {'[low, high]' if wanted == 2 else 'one number'}.")
        thresholds[method] = values
    if thresholds:
        d.save_json("edge_thresholds.json", {"format": "npar-edge-thresholds", "version": 1,
                                             "thresholds": thresholds}, "edge")
