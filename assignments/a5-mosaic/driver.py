"""A5 driver: calls the handout's functions ("What you write") on one photo and writes the files
of "What you submit". Run by `npar-grade a5 --python my_module.py` or
`python -m npar_toolkit.drive a5 my_module.py PHOTO OUTDIR` (see `npar_toolkit/drive.py`).

    density(gray)                                        -> rho        (passed on to lloyd)
    lloyd(initial_points, rho, max_iterations, epsilon)  -> sites      sites.npy
    voronoi_cells(sites, shape)                          -> cells      cells.npy
    stipple(sites, shape, dot_radius)                    -> image      stipples.png
    mosaic(rgb, cells)                                   -> image      mosaic.png

Parameters come from the photo's params.json (`sites`, `epsilon`, `max_iterations`,
`dot_radius`), the handout's defaults otherwise; the initial sites are the handed-out
`initial_points.npy`. One mistake costs one check:
- `density` failing or returning a wrong shape: `lloyd` gets the course's `rho = 1 - gray`.
- `lloyd` failing: `voronoi_cells` labels the handed-out initial points instead (with a note),
  written as sites.npy, the driver's stand-in (the record marks it: the grader does not grade
  it as the student's sites, but grades `cells` against it), so that `cells` and `mosaic` are
  still graded;
  `stipple` is not run (its checks measure where the final sites are; initial points would
  grade the handout's sampling).
- `voronoi_cells` failing: `mosaic` is not run (the grader measures mosaic.png over the
  student's own cells.npy).
Tolerated and noted: `lloyd` returning a tuple whose first value is the (N, 2) sites (with
an iteration count, say): the sites are used. Sites that look like (row, col) instead of
(x, y), labels that look 1-based or transposed, and a stipple image that is mostly black get a
note; nothing is swapped or fixed silently.
"""

# The handed-out files this driver reads (assignment.toml [fixtures] handout).
HANDOUT = ["initial_points.npy"]

DEFAULTS = {"sites": 2000, "epsilon": 0.03, "max_iterations": 40, "dot_radius": 1.0}


def _param(d, name):
    value = d.params.get(name, DEFAULTS[name])
    return type(DEFAULTS[name])(value)


def _float_array(d, value, function, what, files):
    """`value` as a finite float64 array, or None (reported) when it is not one."""
    np = d.np
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        if isinstance(value, tuple) and len(value) <= 4:
            d.fail(function, f"returned a tuple of {len(value)} values; the handout asks for "
                   f"{what} alone", files)
        else:
            d.fail(function, f"returned {type(value).__name__}, which is not a numeric array; "
                   f"the handout asks for {what} ({str(e)[:120]})", files)
        return None
    if array.size and not np.all(np.isfinite(array)):
        d.fail(function, f"returned {int(np.sum(~np.isfinite(array)))} NaN or infinite values; "
               f"the handout asks for {what}", files)
        return None
    return array


def _shape(np, value):
    """The shape of `value` as numpy sees it, or None."""
    try:
        return np.shape(value)
    except (TypeError, ValueError):
        return None


def _density(d, gray):
    """The student's rho, or the course's 1 - gray when it fails (with a note on sites.npy)."""
    np = d.np
    h, w = gray.shape
    value = d.call("density", gray.copy(), files=[])
    if d.ok(value):
        rho = _float_array(d, value, "density", f"rho as a float (H, W) = ({h}, {w}) array", [])
        if rho is not None and rho.shape != (h, w):
            d.fail("density", f"returned an array of shape {rho.shape}; the handout asks for "
                   f"(H, W) = ({h}, {w})", [])
            rho = None
        elif rho is not None and np.any(rho < 0):
            d.note("sites.npy", f"a5.density returned {int(np.sum(rho < 0))} negative values "
                   "(the handout's rho = 1 - gray is never negative); lloyd was given them as is.")
        if rho is not None:
            return rho
    d.note("sites.npy", "a5.density gave no usable rho; lloyd was given the course's "
           "rho = 1 - gray.")
    return 1.0 - gray


def _sites(d, value, n, h, w, initial):
    """The student's sites as an (N, 2) float64 array, or None (reported)."""
    np = d.np
    files = ["sites.npy"]
    if isinstance(value, (tuple, list)) and 2 <= len(value) <= 4 and _shape(np, value[0]) == (n, 2) \
            and all(_shape(np, v) != (n, 2) for v in value[1:]):
        # Unambiguous: the sites and something more (an iteration count, the cells).
        d.note("sites.npy", f"a5.lloyd returned a tuple of {len(value)} values whose first is "
               f"the ({n}, 2) sites; the handout asks for the sites alone: the driver used the "
               "first.")
        value = value[0]
    sites = _float_array(d, value, "lloyd", f"the (N, 2) = ({n}, 2) sites (x, y)", files)
    if sites is None:
        return None
    if sites.shape == (2, n) and n != 2:
        d.fail("lloyd", f"returned an array of shape {sites.shape}, the transpose of the "
               f"handout's (N, 2) = ({n}, 2): one row (x, y) per site", files)
        return None
    if sites.ndim != 2 or sites.shape[1:] != (2,):
        d.fail("lloyd", f"returned an array of shape {sites.shape}; the handout asks for "
               f"(N, 2) = ({n}, 2), one row (x, y) per site", files)
        return None
    if sites.shape[0] != n:
        # Written anyway: the grader names the wrong count (an error on the site checks).
        d.note("sites.npy", f"a5.lloyd returned {sites.shape[0]} sites for {n} initial points; "
               "the handout asks for one site per initial point, in their order.")
        return sites
    # (row, col) instead of (x, y): the sites end within a few px of the initial points, so
    # swapped ones sit near the initial points swapped; on a non-square photo they also only
    # fit the photo transposed.
    near = float(np.mean(np.hypot(*(sites - initial).T)))
    near_swapped = float(np.mean(np.hypot(*(sites[:, ::-1] - initial).T)))

    def inside(p, width, height):
        return float(np.mean((p[:, 0] >= 0) & (p[:, 0] <= width) & (p[:, 1] >= 0)
                             & (p[:, 1] <= height)))

    fits, fits_swapped = inside(sites, w, h), inside(sites, h, w)
    if (near_swapped < 0.5 * near and near_swapped < 3.0) or (
            h != w and fits_swapped > 0.999 and fits < 0.99):
        d.note("sites.npy", f"a5.lloyd's sites look like (row, col): mean distance to the "
               f"initial points {near:.3g} px, to the initial points swapped {near_swapped:.3g} "
               f"px; {100 * fits:.1f} % lie inside the {w} x {h} photo, {100 * fits_swapped:.1f} "
               "% inside it transposed. The handout asks for (x, y) = (column, row); the driver "
               "writes and uses them as returned.")
    return sites


def _cells(d, value, n, h, w):
    """The student's labels as an (H, W) int64 array, or None (reported)."""
    np = d.np
    files = ["cells.npy"]
    try:
        cells = np.asarray(value)
    except (TypeError, ValueError) as e:
        d.fail("voronoi_cells", f"returned {type(value).__name__}, not an array; the handout asks "
               f"for (H, W) = ({h}, {w}) integer labels ({str(e)[:120]})", files)
        return None
    if cells.dtype == object or not (np.issubdtype(cells.dtype, np.integer)
                                     or np.issubdtype(cells.dtype, np.floating)
                                     or cells.dtype == np.bool_):
        d.fail("voronoi_cells", f"returned {type(value).__name__} of dtype {cells.dtype}; the "
               f"handout asks for (H, W) = ({h}, {w}) integer labels", files)
        return None
    if cells.shape != (h, w):
        hint = " (the photo transposed: rows are y, columns x)" if cells.shape == (w, h) else ""
        d.fail("voronoi_cells", f"returned an array of shape {cells.shape}{hint}; the handout "
               f"asks for (H, W) = ({h}, {w})", files)
        return None
    if np.issubdtype(cells.dtype, np.floating):
        if not np.all(np.isfinite(cells)) or np.any(cells != np.round(cells)):
            d.fail("voronoi_cells", "returned float labels that are not whole numbers; the "
                   "handout asks for the 0-based index of each pixel's nearest site", files)
            return None
        d.note("cells.npy", f"a5.voronoi_cells returned {cells.dtype} labels; the driver wrote "
               "them as int64 (the handout asks for int32 or int64).")
    cells = cells.astype(np.int64)
    if cells.size:
        low, high = int(cells.min()), int(cells.max())
        if low >= 1 and high == n:
            d.note("cells.npy", f"a5.voronoi_cells' labels run {low}..{high}: they look 1-based; "
                   "the handout asks for the 0-based index of the nearest site (written as "
                   "returned).")
        elif low < 0 or high >= n:
            d.note("cells.npy", f"a5.voronoi_cells' labels run {low}..{high}; the handout asks "
                   f"for indices 0..{n - 1} of the sites (written as returned).")
    return cells


def _image(d, value, function, name, shape, what):
    """`value` with the (H, W[, 3]) `shape`, or None (reported); save_png checks the rest."""
    np = d.np
    from PIL import Image

    if isinstance(value, Image.Image):
        return value
    try:
        array = np.asarray(value)
    except (TypeError, ValueError) as e:
        d.fail(function, f"returned {type(value).__name__}, not an image; the handout asks for "
               f"{what} ({str(e)[:120]})", [name])
        return None
    if array.dtype == object or not (np.issubdtype(array.dtype, np.number)
                                     or array.dtype == np.bool_):
        d.fail(function, f"returned {type(value).__name__} of dtype {array.dtype}; the handout "
               f"asks for {what}", [name])
        return None
    if array.shape[:2] != shape[:2] or array.ndim != len(shape):
        swapped = array.shape[:2] == shape[1::-1] and shape[0] != shape[1]
        hint = " (the photo transposed: rows are y, columns x)" if swapped else ""
        d.fail(function, f"returned an array of shape {array.shape}{hint}; the handout asks "
               f"for {what}", [name])
        return None
    return array


def drive(d):
    np = d.np
    rgb = d.rgb()
    gray = d.gray()
    h, w = gray.shape
    n = _param(d, "sites")
    epsilon = _param(d, "epsilon")
    max_iterations = _param(d, "max_iterations")
    dot_radius = _param(d, "dot_radius")
    initial = np.asarray(d.read_npy("initial_points.npy"), dtype=np.float64)
    if initial.ndim == 2 and initial.shape[1] == 2:
        n = initial.shape[0]

    # density -> lloyd -> sites.npy
    rho = _density(d, gray)
    value = d.call("lloyd", initial.copy(), rho.copy(), max_iterations, epsilon,
                   files=["sites.npy"])
    sites = None
    if d.ok(value):
        sites = _sites(d, value, n, h, w, initial)
        if sites is not None and not d.save_npy("sites.npy", sites, "lloyd", ndim=2):
            sites = None

    # voronoi_cells -> cells.npy (from the initial points when lloyd failed: they are written
    # as sites.npy, the driver's stand-in, which the grader does not grade as the student's but
    # grades cells.npy against)
    labelled = sites
    if sites is None:
        labelled = initial
        d.stand_in("sites.npy", initial, "lloyd", "float64", "")
        d.note("cells.npy", "a5.lloyd failed: a5.voronoi_cells labelled the handed-out "
               "initial_points.npy instead (written as sites.npy, the driver's stand-in), so "
               "that cells.npy and mosaic.png are graded.")
    value = d.call("voronoi_cells", labelled.copy(), (h, w), files=["cells.npy"])
    cells = None
    if d.ok(value):
        cells = _cells(d, value, len(labelled), h, w)
        if cells is not None and not d.save_npy("cells.npy", cells, "voronoi_cells",
                                                dtype="int64", ndim=2):
            cells = None

    # stipple -> stipples.png
    if sites is None:
        d.blocked("stipple", "lloyd", ["stipples.png"], "the stipples are drawn at its sites")
    else:
        value = d.call("stipple", sites.copy(), (h, w), dot_radius, files=["stipples.png"])
        if d.ok(value):
            image = _image(d, value, "stipple", "stipples.png", (h, w),
                           f"a gray (H, W) = ({h}, {w}) image, black dots on white")
            if image is not None and d.save_png("stipples.png", image, "stipple", mode="L"):
                from PIL import Image

                with Image.open(f"{d.outdir}/stipples.png") as img:
                    mean = float(np.asarray(img.convert("L"), dtype=np.float64).mean()) / 255.0
                if mean < 0.5:
                    d.note("stipples.png", f"stipples.png is mostly black (mean intensity "
                           f"{mean:.2f}): the handout asks for black dots (0) on white paper "
                           "(1); written as returned.")

    # mosaic -> mosaic.png, over the cells just written
    if cells is None:
        d.blocked("mosaic", "voronoi_cells", ["mosaic.png"], "the mosaic is graded over cells.npy")
        return
    value = d.call("mosaic", rgb.copy(), cells.copy(), files=["mosaic.png"])
    if d.ok(value):
        image = _image(d, value, "mosaic", "mosaic.png", (h, w, 3),
                       f"an RGB (H, W, 3) = ({h}, {w}, 3) image")
        if image is not None:
            d.save_png("mosaic.png", image, "mosaic", mode="RGB")
