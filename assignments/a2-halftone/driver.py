"""A2 driver: calls the handout's functions ("What you write") on one photo and writes the files
of "What you submit". Run by `npar-grade a2 --python my_module.py` or
`python -m npar_toolkit.drive a2 my_module.py PHOTO OUTDIR` (see `npar_toolkit/drive.py`).

    subdivide(gray, depth)                    -> regions.npy
    centres(regions)                          -> points.npy
    tour(points)                              -> tour.npy
    render_dots(points, shape, dot_radius)    -> dots.png
    render_edges(regions, shape, line_width)  -> edges.png
    render_tiles(regions, shape, line_width, inset) -> tiles.png
    render_loops(regions, shape, line_width, inset) -> loops.png
    render_path(points, order, shape, line_width)   -> path.png

`gray` is the course's gray of the photo (the handout's Conventions); `shape` is the photo's
(H, W); depth, dot_radius, line_width and inset come from the photo's params.json (the
handout's defaults otherwise). Every function gets the student's own upstream values, so one
mistake costs one check: when `centres` fails the renderers and `tour` get the driver's region
centres, when `tour` fails (or returns indices outside 0..N-1) `render_path` gets the tour
0, 1, ..., N-1 (the depth-first order), each with a note on the files drawn from it. When
`subdivide` fails the others get the same recursion cut at midpoints (equal areas, not equal
ink: it gives away nothing of the assignment and keeps the tour, the dot positions and the
drawings checkable; every file made from it says so in a note, and the styles' tone checks
fail with it). Tolerated and noted: regions or points returned as one row per column
((4, N), (2, N), or a tuple of their columns such as `(xs, ys)`), written and used as
(N, 4), (N, 2). Points or regions that only fit the photo transposed are named
("(row, col)"), never swapped; images are checked for the photo's (H, W) and noted when they
look inverted (white ink on black).
"""

DEFAULTS = {"depth": 12, "dot_radius": 1.0, "line_width": 0.5, "inset": 0.5}
DOWNSTREAM = [("centres", ["points.npy"]), ("tour", ["tour.npy"]),
              ("render_dots", ["dots.png"]), ("render_edges", ["edges.png"]),
              ("render_tiles", ["tiles.png"]), ("render_loops", ["loops.png"]),
              ("render_path", ["path.png"])]


# Deepest subdivision the driver's stand-in makes (2^16 regions); deeper, nothing stands in.
MAX_STAND_IN_DEPTH = 16


def _midpoint_regions(np, width, height, depth):
    """The stand-in when `subdivide` fails: the same recursion cut at midpoints (equal areas),
    depth first. It keeps the other functions checkable, not the tone."""
    regions = np.array([[0.0, 0.0, float(width), float(height)]])
    for _ in range(depth):
        x0, y0, x1, y1 = regions.T
        vertical = (x1 - x0) >= (y1 - y0)
        first, second = regions.copy(), regions.copy()
        first[vertical, 2] = second[vertical, 0] = (x0[vertical] + x1[vertical]) / 2
        first[~vertical, 3] = second[~vertical, 1] = (y0[~vertical] + y1[~vertical]) / 2
        regions = np.stack([first, second], axis=1).reshape(-1, 4)
    return regions


def _param(d, name, kind):
    try:
        return kind(d.params.get(name, DEFAULTS[name]))
    except (TypeError, ValueError):
        return kind(DEFAULTS[name])


def _describe(np, value):
    if value is None:
        return "None (a missing return statement?)"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} ({value.dtype})"
    if isinstance(value, (list, tuple)):
        return f"a {type(value).__name__} of {len(value)} items"
    return f"{type(value).__name__}"


def _table(d, value, by, name, columns, what):
    """`value` as a float64 (N, columns) array, or None (reported) when it is not one."""
    np = d.np
    try:
        if value is None:
            raise TypeError("None")
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        d.fail(by, f"returned {_describe(np, value)}, not a numeric array; the handout asks for "
               f"{what}", [name])
        return None
    if array.ndim == 2 and array.shape[1] == columns:
        return array
    if array.ndim == 2 and array.shape[0] == columns and array.shape[1] > columns:
        # Unambiguous: one row per column of the handout's table (a tuple of `columns`
        # arrays, or the table transposed). Written as (N, columns), said so.
        returned = (f"a tuple of {columns} arrays of {array.shape[1]} values"
                    if isinstance(value, (tuple, list)) else f"an array of shape {array.shape}")
        d.note(name, f"a2.{by} returned {returned}; the handout asks for {what} (shape "
               f"(N, {columns})): the driver wrote and used it transposed, "
               f"{(array.shape[1], columns)}.")
        return array.T.copy()
    d.fail(by, f"returned {_describe(np, array)} for {name}; the handout asks for {what}",
           [name])
    return None


def _transposed(d, name, by, xs, ys, width, height, what):
    """Notes `name` when its (x, y) only fit the photo as (row, col)."""
    np = d.np
    if width == height or xs.size == 0 or not (np.all(np.isfinite(xs)) and
                                               np.all(np.isfinite(ys))):
        return
    tol = 1e-6
    fits = xs.max() <= width + tol and ys.max() <= height + tol
    swapped = xs.max() <= height + tol and ys.max() <= width + tol
    if not fits and swapped:
        d.note(name, f"a2.{by}: the {what} only fit the {width} x {height} photo transposed: "
               "they look like (row, col); the handout asks for (x, y) = (column, row).")


def _save_regions(d, value, width, height):
    if not d.ok(value):
        return None
    regions = _table(d, value, "subdivide", "regions.npy", 4,
                     "float64 (N, 4) rows [x0, y0, x1, y1]")
    if regions is None or not d.save_npy("regions.npy", regions, "subdivide", ndim=2):
        return None
    _transposed(d, "regions.npy", "subdivide", regions[:, [0, 2]], regions[:, [1, 3]], width,
                height, "regions' corners")
    return regions


def _save_points(d, value, regions, width, height):
    """The student's centres when usable, else the driver's (with a note), for downstream."""
    np = d.np
    points = None
    if d.ok(value):
        points = _table(d, value, "centres", "points.npy", 2, "float64 (N, 2) rows (x, y)")
        if points is not None:
            if d.save_npy("points.npy", points, "centres", ndim=2):
                _transposed(d, "points.npy", "centres", points[:, 0], points[:, 1], width,
                            height, "points")
            else:
                points = None
    if points is not None:
        return points, ""
    stand_in = np.column_stack([(regions[:, 0] + regions[:, 2]) / 2,
                                (regions[:, 1] + regions[:, 3]) / 2])
    return stand_in, "the driver's region centres (a2.centres failed)"


def _save_tour(d, value, n):
    """The saved tour (int64) or None; the tour render_path gets and why."""
    np = d.np
    order = None
    if d.ok(value):
        try:
            array = np.asarray(value)
            numeric = array.dtype.kind in "iuf" or array.dtype == np.bool_
        except (TypeError, ValueError):
            array, numeric = None, False
        if array is None or not numeric:
            d.fail("tour", f"returned {_describe(np, value)}, not an array of indices; the "
                   "handout asks for int64 (N,), a permutation of 0..N-1", ["tour.npy"])
        elif array.ndim != 1:
            d.fail("tour", f"returned {_describe(np, array)}; the handout asks for int64 (N,), "
                   "a permutation of 0..N-1", ["tour.npy"])
        elif array.dtype.kind == "f" and not (np.all(np.isfinite(array))
                                              and np.all(array == np.round(array))):
            d.fail("tour", "returned non-integer values; the handout asks for int64 indices "
                   "0..N-1", ["tour.npy"])
        else:
            order = array.astype(np.int64)
            if array.dtype.kind == "f":
                d.note("tour.npy", f"a2.tour returned {array.dtype} values; the driver wrote "
                       "them as int64.")
            if not d.save_npy("tour.npy", order, "tour", dtype="int64", ndim=1):
                order = None
            elif order.size == n > 0 and order.min() == 1 and order.max() == n:
                d.note("tour.npy", "a2.tour: the indices run 1..N: they look 1-based; the "
                       "handout asks for 0..N-1.")
    if order is not None and (order.size == 0 or (order.min() >= 0 and order.max() < n)):
        return order, ""
    why = ("a2.tour failed" if order is None else
           "a2.tour returned indices outside 0..N-1")
    return np.arange(n, dtype=np.int64), f"the tour 0, 1, ..., N-1 ({why})"


def _save_image(d, name, value, by, height, width):
    """Writes the style image `value` as `name` after checking it is (H, W) (or (H, W, 3))."""
    np = d.np
    if not d.ok(value):
        return False
    try:
        from PIL import Image

        if isinstance(value, Image.Image):
            value = np.asarray(value.convert("L"))
    except ImportError:
        pass
    try:
        if value is None:
            raise TypeError("None")
        array = np.asarray(value)
        if array.dtype == object:
            array = array.astype(np.float64)
    except (TypeError, ValueError):
        d.fail(by, f"returned {_describe(np, value)}, not an image; the handout asks for an "
               f"({height}, {width}) array", [name])
        return False
    if array.ndim == 3 and array.shape[2] == 1:
        array = array[:, :, 0]
    mode = "L" if array.ndim == 2 else "RGB"
    if array.ndim not in (2, 3) or (array.ndim == 3 and array.shape[2] not in (3, 4)):
        d.fail(by, f"returned {_describe(np, array)} for {name}; the handout asks for the "
               f"gray image ({height}, {width})", [name])
        return False
    if array.shape[:2] != (height, width):
        hint = ""
        if array.shape[:2] == (width, height):
            hint = " (it looks transposed: rows are y, columns x)"
        d.fail(by, f"returned an image of shape {array.shape} for {name}; the photo is "
               f"(H, W) = ({height}, {width}){hint}", [name])
        return False
    if not d.save_png(name, array, by, mode=mode):
        return False
    try:
        if array.dtype == np.bool_:
            mean = float(array.mean())
        elif array.dtype == np.uint8:
            mean = float(array.mean()) / 255.0
        else:
            floats = np.asarray(array, dtype=np.float64)
            mean = float(floats.mean()) / (255.0 if floats.max() > 1.5 else 1.0)
        if mean < 0.35:
            d.note(name, f"a2.{by}: the image is mostly black (mean {mean:.2f}): if it draws "
                   "ink as 1 (white), the handout asks for black ink (0) on white paper (1).")
    except (TypeError, ValueError):
        pass
    return True


def drive(d):
    np = d.np
    depth = _param(d, "depth", int)
    dot_radius = _param(d, "dot_radius", float)
    line_width = _param(d, "line_width", float)
    inset = _param(d, "inset", float)
    gray = d.gray()
    height, width = gray.shape
    shape = (height, width)

    value = d.call("subdivide", gray.copy(), depth, files=["regions.npy"])
    regions = _save_regions(d, value, width, height)
    regions_why = ""
    if regions is None:
        if not 0 <= depth <= MAX_STAND_IN_DEPTH:
            for function, files in DOWNSTREAM:
                d.blocked(function, "subdivide", files)
            return
        regions = _midpoint_regions(np, width, height, depth)
        regions_why = ("the driver's midpoint subdivision (a2.subdivide failed; equal areas, "
                       "not equal ink, so it does not follow the photo's tone)")

    def noted(name, written, *whys):
        if written:
            for why in whys:
                if why:
                    d.note(name, f"made from {why}.")

    value = d.call("centres", regions.copy(), files=["points.npy"])
    points, points_why = _save_points(d, value, regions, width, height)
    noted("points.npy", d.ok(value), regions_why)

    value = d.call("tour", points.copy(), files=["tour.npy"])
    order, order_why = _save_tour(d, value, len(points))
    noted("tour.npy", d.ok(value), regions_why, points_why)

    name = "dots.png"
    value = d.call("render_dots", points.copy(), shape, dot_radius, files=[name])
    noted(name, _save_image(d, name, value, "render_dots", height, width), regions_why,
          points_why)
    for style, extra in [("edges", ()), ("tiles", (inset,)), ("loops", (inset,))]:
        name = f"{style}.png"
        value = d.call(f"render_{style}", regions.copy(), shape, line_width, *extra,
                       files=[name])
        noted(name, _save_image(d, name, value, f"render_{style}", height, width), regions_why)
    name = "path.png"
    value = d.call("render_path", points.copy(), order.copy(), shape, line_width, files=[name])
    noted(name, _save_image(d, name, value, "render_path", height, width), regions_why,
          points_why, order_why)
