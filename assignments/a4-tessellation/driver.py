"""A4 driver: calls the handout's functions ("What you write") on one photo and writes the files
of "What you submit". Run by `npar-grade a4 --python my_module.py` or
`python -m npar_toolkit.drive a4 my_module.py PHOTO OUTDIR` (see `npar_toolkit/drive.py`).

For each field F of the photo's `params.json` (`field`: both, etf or lorentz):
- `trace_curves(etf, seeds, field=F, step, max_steps, charge_scale)` -> `curves_F.png`
  (the handed-out `etf.npy`, read into float64, and `seeds.npy`; any nonzero value is a curve
  pixel, written 255);
- `label_regions(curves)` -> `labels_F.npy` (int32), from the student's own curves as written;
- `mosaic(rgb, labels)` -> `mosaic_F.png`, from the photo and the student's own labels.

The grader reads each file against the student's own upstream files (labels against
`curves_F.png`, the mosaic against `labels_F.npy`), and the handout hands out neither curves
nor labels, so when `trace_curves` fails the downstream files of that field are reported as
blocked by it; the other field still runs. When `label_regions` fails (missing, raising, a
wrong value), the driver labels the student's own curves itself (4-connected regions, -1 on
curves) and gives them to `mosaic`: labels_F.npy is written as the driver's stand-in, which
the grader does not grade as the student's (the record marks it), and the mosaic is graded.
Tolerated and noted: `(labels, count)` as `scipy.ndimage.label` returns it, curves returned
transposed ((W, H) on a photo that is not square; on a square one, a map that holds every
seed only when read as curve[x, y]; used transposed back), a mosaic on 0..255 (drive.py
divides it by 255).
"""

# The handed-out files this driver reads (assignment.toml [fixtures] handout).
HANDOUT = ["etf.npy", "seeds.npy"]

FIELDS = ("etf", "lorentz")


def _fields(d):
    choice = str(d.params.get("field", "both")).lower()
    return [choice] if choice in FIELDS else list(FIELDS)


def _shape_text(value):
    """`an array of shape (3, 3)`, `a list of shape (2, 5)`, `None`, `str`: what was returned."""
    if value is None:
        return "None"
    try:
        shape = getattr(value, "shape", None)
        if shape is not None and not callable(shape):
            return f"an array of shape {tuple(shape)}"
        if isinstance(value, (list, tuple)):
            import numpy as np

            return f"a {type(value).__name__} of shape {np.shape(value)}"
    except Exception:  # noqa: BLE001 - a student's object may raise anything
        pass
    return type(value).__name__


def _what(value, array):
    """What a value that is not a numeric array is: `None`, `str`, `bool values`, ..."""
    if array.ndim == 0 or array.dtype == object:
        return _shape_text(value) if array.ndim == 0 or value is None else (
            f"{_shape_text(value)} holding {type(array.flat[0]).__name__} values"
            if array.size else _shape_text(value))
    return f"{array.dtype} values"


def _seeds_on(curves, seeds):
    """How many seeds (x, y) lie on a curve pixel of `curves` read as curve[row, col], and read
    as curve[x, y] (transposed), over the seeds inside the map."""
    h, w = curves.shape
    on = on_t = 0
    for x, y in seeds:
        c, r = int(x), int(y)
        if 0 <= r < h and 0 <= c < w:
            on += bool(curves[r, c])
            on_t += bool(curves[c, r]) if c < h and r < w else 0
    return on, on_t


def _curves(d, value, name, shape, seeds):
    """The curve map (H, W) bool from the student's value (nonzero = curve), or None."""
    np = d.np
    try:
        array = np.asarray(value)
    except Exception as e:  # noqa: BLE001 - a student's object may raise anything
        d.fail("trace_curves", f"returned {type(value).__name__}, not an array, for {name}: "
               f"{str(e)[:200]}; the handout asks for an (H, W) bool array", [name])
        return None
    if array.dtype == object or array.dtype.kind not in "biuf":
        d.fail("trace_curves", f"returned {_what(value, array)} for {name}; the handout asks "
               "for an (H, W) bool array (True on curve pixels)", [name])
        return None
    if array.ndim == 2 and array.shape == shape[::-1] and shape[0] != shape[1]:
        # Unambiguous on a photo that is not square: (x, y) indexing. Used transposed back.
        d.note(name, f"a4.trace_curves returned shape {array.shape}, the photo's (H, W) = "
               f"{shape} transposed (curve[x, y] instead of curve[y, x]?); the driver wrote "
               "and used it transposed back.")
        array = array.T
    if array.ndim == 2 and array.shape == shape and shape[0] == shape[1] and len(seeds):
        # On a square photo the shape cannot tell; the seeds can: every seed's pixel is a
        # curve pixel (the handout's invariant), so a map holding them only as curve[x, y] is
        # transposed.
        on, on_t = _seeds_on(array != 0, seeds)
        n = len(seeds)
        if on_t >= 0.99 * n and on <= 0.9 * n:
            d.note(name, f"a4.trace_curves returned a map that holds every seed's pixel only "
                   f"read as curve[x, y] ({on_t} of {n} seeds; as curve[y, x]: {on}): "
                   "transposed (curve[x, y] instead of curve[y, x]?); the driver wrote and "
                   "used it transposed back.")
            array = array.T
    if array.shape != shape:
        d.fail("trace_curves", f"returned {_shape_text(value)} for {name}; the handout asks "
               f"for the photo's (H, W) = {shape}", [name])
        return None
    if array.dtype.kind == "f" and not np.all(np.isfinite(array)):
        d.fail("trace_curves", f"returned NaN or infinite values for {name}", [name])
        return None
    return array != 0


def _labels(d, value, name, shape):
    """The labels (H, W) int32 from the student's value, or None."""
    np = d.np
    if (isinstance(value, tuple) and len(value) == 2 and getattr(value[0], "ndim", 0) == 2
            and np.ndim(value[1]) == 0):
        d.note(name, "a4.label_regions returned (labels, count) as scipy.ndimage.label does; "
                     "the driver used the labels (the handout asks for the labels only).")
        value = value[0]
    try:
        array = np.asarray(value)
    except Exception as e:  # noqa: BLE001 - a student's object may raise anything
        d.fail("label_regions", f"returned {type(value).__name__}, not an array, for {name}: "
               f"{str(e)[:200]}; the handout asks for an (H, W) integer array", [name])
        return None
    if array.dtype == object or array.dtype.kind not in "iuf":
        d.fail("label_regions", f"returned {_what(value, array)} for {name}; the handout asks "
               "for integer region ids 0..K-1 and -1 on curve pixels", [name])
        return None
    if array.shape != shape:
        d.fail("label_regions", f"returned {_shape_text(value)} for {name}; the handout asks "
               f"for the photo's (H, W) = {shape}", [name])
        return None
    if array.dtype.kind == "f":
        if not np.all(np.isfinite(array)) or not np.all(array == np.round(array)):
            d.fail("label_regions", f"returned non-integer values for {name}; the handout asks "
                   "for integer region ids 0..K-1 and -1 on curve pixels", [name])
            return None
    if array.size and (array.min() < -(2 ** 31) or array.max() >= 2 ** 31):
        d.fail("label_regions", f"returned ids out of the int32 range for {name} (min "
               f"{array.min()}, max {array.max()})", [name])
        return None
    return array.astype(np.int32)


def _label_regions(np, curves):
    """The handout's labels of `curves` (H, W) bool: regions 0..K-1 by 4-connectivity in the
    order of their first pixel (row by row), -1 on curve pixels. Runs of free pixels are
    joined with the runs they touch in the row above (union-find): a stand-in when the
    student's `label_regions` fails."""
    h, w = curves.shape
    free = ~np.asarray(curves, dtype=bool)
    parent = []

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    rows, above = [], []
    for r in range(h):
        step = np.diff(np.concatenate([[0], free[r].astype(np.int8), [0]]))
        runs, j = [], 0
        for start, end in zip(np.flatnonzero(step == 1).tolist(),
                              np.flatnonzero(step == -1).tolist()):
            run = len(parent)
            parent.append(run)
            while j < len(above) and above[j][1] <= start:
                j += 1
            k = j
            while k < len(above) and above[k][0] < end:
                a, b = find(run), find(above[k][2])
                if a != b:
                    parent[max(a, b)] = min(a, b)
                k += 1
            runs.append((start, end, run))
        rows.append(runs)
        above = runs
    labels = np.full((h, w), -1, dtype=np.int32)
    ids = {}
    for r, runs in enumerate(rows):
        for start, end, run in runs:
            labels[r, start:end] = ids.setdefault(find(run), len(ids))
    return labels


def _mosaic_shape_ok(d, value, name, shape):
    """Whether the student's mosaic is (H, W, 3) (or 4 channels, or a PIL image of that size);
    drive.py's save_png checks the values."""
    size = getattr(value, "size", None)
    if hasattr(value, "convert") and isinstance(size, tuple):  # a PIL image: (W, H)
        got = (size[1], size[0])
        channels = 3
    else:
        try:
            array = d.np.asarray(value)
        except Exception as e:  # noqa: BLE001 - a student's object may raise anything
            d.fail("mosaic", f"returned {type(value).__name__}, not an array, for {name}: "
                   f"{str(e)[:200]}; the handout asks for an (H, W, 3) RGB array", [name])
            return False
        got, channels = tuple(array.shape[:2]), (array.shape[2] if array.ndim == 3 else 0)
        if array.ndim != 3:
            what = _shape_text(value) if array.ndim == 0 else _shape_text(array)
            d.fail("mosaic", f"returned {what} for {name}; the handout asks for "
                   f"(H, W, 3) = {shape + (3,)} RGB", [name])
            return False
    if got != shape or channels not in (3, 4):
        d.fail("mosaic", f"returned an image of size {got} with {channels} channels for {name}; "
               f"the handout asks for (H, W, 3) = {shape + (3,)} RGB", [name])
        return False
    return True


def drive(d):
    np = d.np
    etf = d.read_npy("etf.npy").astype(np.float64)
    seeds = d.read_npy("seeds.npy").astype(np.float64)
    shape = tuple(etf.shape[:2])
    rgb = d.rgb()
    step = float(d.params.get("step", 1.0))
    max_steps = int(d.params.get("max_steps", 500))
    charge_scale = float(d.params.get("charge_scale", 5e-4))

    for field in _fields(d):
        curves_png, labels_npy, mosaic_png = (f"curves_{field}.png", f"labels_{field}.npy",
                                              f"mosaic_{field}.png")
        value = d.call("trace_curves", etf.copy(), seeds.copy(), field=field, step=step,
                       max_steps=max_steps, charge_scale=charge_scale, files=[curves_png])
        curves = _curves(d, value, curves_png, shape, seeds) if d.ok(value) else None
        if curves is None or not d.save_png(curves_png, curves, "trace_curves"):
            d.blocked("label_regions", "trace_curves", [labels_npy])
            d.blocked("mosaic", "trace_curves", [mosaic_png])
            continue

        value = d.call("label_regions", curves.copy(), files=[labels_npy])
        labels = _labels(d, value, labels_npy, shape) if d.ok(value) else None
        if labels is None or not d.save_npy(labels_npy, labels, "label_regions", dtype="int32",
                                            ndim=2):
            # The labels follow from the student's own curves: the driver labels them, so
            # that the mosaic is graded; the labels' own check is not (the record says so).
            labels = _label_regions(np, curves)
            d.stand_in(labels_npy, labels, "label_regions", "int32",
                       f"a4.label_regions gave no labels, so the driver labelled your "
                       f"{curves_png} itself (regions by 4-connectivity, -1 on curve pixels) "
                       f"and gave them to a4.mosaic, so that {mosaic_png} is graded.")

        value = d.call("mosaic", rgb.copy(), labels.copy(), files=[mosaic_png])
        if d.ok(value) and _mosaic_shape_ok(d, value, mosaic_png, shape):
            d.save_png(mosaic_png, value, "mosaic", mode="RGB")
