"""A3 driver: calls the handout's functions ("What you write") on one photo and writes the files
of "What you submit". Run by `npar-grade a3 --python lines.py` or
`python -m npar_toolkit.drive a3 lines.py PHOTO OUTDIR` (see `npar_toolkit/drive.py`).

    edge_tangent_flow(gray, radius, eta, iterations)            -> etf.npy    (H, W, 2)
    fdog(gray, etf, sigma_m, sigma_c, rho, tau, iterations)     -> fdog.npy   (H, W)
    threshold(H, tau)                                           -> lines.png  (H, W)
    line_integral_convolution(noise, etf, length)  (optional)   -> etf_lic.png (not graded)

`gray` is the course's gray of the photo (float64 on 0..1); the parameters are the photo's
params.json values (handout defaults when absent). Each function gets the student's own upstream
result; when that function failed (missing, raised, or a value of the wrong shape or with NaN),
the downstream files are reported as blocked by it (nothing is handed out to stand in: the
core driver looks up only the files `HANDOUT` names, none here). Tolerated and noted: an
ETF returned channels first, (2, H, W) (used channels last), and an ETF or H one or two
pixels short on each side, as a loop over the valid pixels gives (its outermost values
repeated outward: only the border differs). Noted, never changed: an ETF whose x and y
components look swapped, and a drawing that is mostly black (the line mask instead of black
lines on white).
"""

# A3 hands out nothing beside the photo.
HANDOUT = []

ETF_DEFAULTS = {"radius": 5.0, "eta": 1.0, "iterations": 3}
FDOG_DEFAULTS = {"sigma_m": 3.0, "sigma_c": 1.0, "rho": 0.99, "tau": 0.99, "iterations": 1}


def _params(d, table, defaults):
    given = d.params.get(table, {})
    if not isinstance(given, dict):
        given = {}
    return {key: given.get(key, value) for key, value in defaults.items()}


def _field(d, value, function, name, shape, what):
    """`value` as a float64 array of `shape`, or None after `d.fail` naming what came back."""
    np = d.np
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        d.fail(function, f"returned {type(value).__name__}, not a numeric array; the handout asks "
               f"for {what}", [name])
        return None
    if len(shape) == 3 and array.shape == (shape[2], shape[0], shape[1]) \
            and shape[2] not in shape[:2]:
        # Unambiguous: the components first. Used channels last, said so.
        d.note(name, f"a3.{function} returned shape {array.shape}, channels first; the "
               f"handout asks for {what} = {shape}: the driver wrote and used it channels "
               "last.")
        array = np.moveaxis(array, 0, -1)
    short = [k for k in (1, 2) if array.shape == (shape[0] - 2 * k, shape[1] - 2 * k)
             + tuple(shape[2:])]
    if short and array.size:
        # A valid-size loop (k pixels short on each side): its border repeated outward.
        k = short[0]
        d.note(name, f"a3.{function} returned shape {array.shape}, {k} pixel{'s' * (k > 1)} "
               f"short of {shape} on each side (a loop over the valid pixels only?); the "
               f"driver repeated its outermost values outward to {shape} (the handout asks for "
               "every pixel, the image replicated beyond its border), so the border "
               f"differs from the canonical {name}.")
        pad = [(k, k), (k, k)] + [(0, 0)] * (len(shape) - 2)
        array = np.pad(array, pad, mode="edge")
    if array.shape != shape:
        hint = ""
        if isinstance(value, tuple):
            hint = f" (a tuple of {len(value)}; return the array alone)"
        d.fail(function, f"returned {type(value).__name__} of shape {array.shape} for {name}; "
               f"the handout asks for {what} = {shape}{hint}", [name])
        return None
    if not np.all(np.isfinite(array)):
        d.fail(function, f"returned NaN or infinite values for {name}", [name])
        return None
    return array


def _stand_in(d, name, shape, upstream, downstream, files, failed=None):
    """The canonical `name` of a fixture photo for the downstream function and the note for the
    files computed from it; (None, "") and the downstream `files` reported as blocked when there
    is none (a photo outside the fixtures)."""
    np = d.np
    try:
        array = np.asarray(d.read_npy(name), dtype=np.float64)
    except Exception:  # noqa: BLE001 - no canonical file beside a photo outside the fixtures
        array = None
    if array is None or array.shape != shape:
        d.blocked(downstream, failed or upstream, files)
        return None, ""
    return array, (f"computed from the canonical {name} (a3.{upstream} failed), so that it "
                   f"grades a3.{downstream} alone.")


def _sobel_tangents(d, gray):
    """t⁰ = (−g_y, g_x) / ‖g‖ of the course's Sobel gradient and ĝ, to name a swapped field."""
    np = d.np
    p = np.pad(gray, 1, mode="edge")
    gx = (p[:-2, 2:] + 2 * p[1:-1, 2:] + p[2:, 2:]) - (p[:-2, :-2] + 2 * p[1:-1, :-2] + p[2:, :-2])
    gy = (p[2:, :-2] + 2 * p[2:, 1:-1] + p[2:, 2:]) - (p[:-2, :-2] + 2 * p[:-2, 1:-1] + p[:-2, 2:])
    mag = np.hypot(gx, gy)
    top = mag.max() if mag.size else 0.0
    with np.errstate(invalid="ignore", divide="ignore"):
        t0 = np.stack([-gy, gx], axis=-1) / mag[..., None]
    return t0, (mag / top if top > 1e-12 else np.zeros_like(mag))


def _note_swapped(d, etf, gray):
    np = d.np
    t0, strength = _sobel_tangents(d, gray)
    strong = strength > 0.1
    if strong.sum() < 50:
        return
    a, b = etf[strong], t0[strong]
    straight = float(np.mean(np.abs(np.sum(a * b, axis=-1))))
    swapped = float(np.mean(np.abs(np.sum(a[:, ::-1] * b, axis=-1))))
    # The refined field agrees with t⁰ to about 0.92 at strong edges; swapped, to about 0.5.
    if swapped > 0.8 and straight < swapped - 0.25:
        d.note("etf.npy", f"a3.edge_tangent_flow's field looks like (y, x) components: swapped, it "
                          f"follows the edges (mean |cos| {swapped:.3f} against the rotated Sobel "
                          f"gradient, {straight:.3f} as written); the handout asks for "
                          "[..., 0] = x (column), [..., 1] = y (row).")


def drive(d):
    np = d.np
    gray = d.gray()
    shape = gray.shape
    etf_p = _params(d, "etf", ETF_DEFAULTS)
    fdog_p = _params(d, "fdog", FDOG_DEFAULTS)

    # 1. Edge tangent flow (Sec. 2, Eqs. 1-5).
    value = d.call("edge_tangent_flow", gray.copy(), radius=float(etf_p["radius"]),
                   eta=float(etf_p["eta"]), iterations=int(etf_p["iterations"]),
                   files=["etf.npy"])
    etf, etf_note = None, ""
    if d.ok(value):
        etf = _field(d, value, "edge_tangent_flow", "etf.npy", shape + (2,),
                     "unit tangents [x, y] of shape (H, W, 2)")
        if etf is not None:
            d.save_npy("etf.npy", etf, "edge_tangent_flow", ndim=3)
            _note_swapped(d, etf, gray)
    if etf is None:
        etf, etf_note = _stand_in(d, "etf.npy", shape + (2,), "edge_tangent_flow", "fdog",
                                  ["fdog.npy"])

    # 2. Flow-based DoG (Sec. 3, Eqs. 6-9, iterated as Sec. 3.2 says).
    response, fdog_note = None, ""
    if etf is not None:
        value = d.call("fdog", gray.copy(), etf.copy(), sigma_m=float(fdog_p["sigma_m"]),
                       sigma_c=float(fdog_p["sigma_c"]), rho=float(fdog_p["rho"]),
                       tau=float(fdog_p["tau"]), iterations=int(fdog_p["iterations"]),
                       files=["fdog.npy"])
        if d.ok(value):
            response = _field(d, value, "fdog", "fdog.npy", shape, "the response H of shape (H, W)")
            if response is not None and d.save_npy("fdog.npy", response, "fdog", ndim=2):
                if etf_note:
                    d.note("fdog.npy", etf_note)
                    fdog_note = ("thresholds the H of a3.fdog run on the canonical etf.npy "
                                 "(a3.edge_tangent_flow failed).")
    if response is None:
        response, fdog_note = _stand_in(d, "fdog.npy", shape, "fdog", "threshold", ["lines.png"],
                                        "fdog" if etf is not None else "edge_tangent_flow")

    # 3. Threshold (Eq. 10).
    if response is not None:
        value = d.call("threshold", response.copy(), tau=float(fdog_p["tau"]), files=["lines.png"])
        if d.ok(value):
            drawing = _drawing(d, value, shape)
            if drawing is not None and d.save_png("lines.png", drawing, "threshold", mode="L"):
                if fdog_note:
                    d.note("lines.png", fdog_note)
                _note_inverted(d)

    # Optional, not graded: the LIC of seeded noise along the flow (handout Sec. 3).
    lic = getattr(d.module, "line_integral_convolution", None) if d.module else None
    if callable(lic) and etf is not None:
        seed = d.params.get("seed", 1)
        noise = np.random.default_rng(seed if isinstance(seed, int) else 1).random(shape)
        value = d.call("line_integral_convolution", noise, etf.copy(),
                       length=int(d.params.get("lic_length", 10)), files=["etf_lic.png"])
        d.save_png("etf_lic.png", value, "line_integral_convolution", mode="L")


def _drawing(d, value, shape):
    """The student's drawing as an array the driver can save (bool, uint8 or floats), or None."""
    np = d.np
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):
        array = None
    if array is None or array.dtype.kind not in "buif":
        d.fail("threshold", f"returned {type(value).__name__}, not an image; the handout asks "
               "for an (H, W) array, 0 (black) on lines and 1 or 255 (white) elsewhere",
               ["lines.png"])
        return None
    if array.shape != shape:
        d.fail("threshold", f"returned an array of shape {array.shape} for lines.png; the "
               f"handout asks for (H, W) = {shape}", ["lines.png"])
        return None
    if array.dtype.kind in "iu":
        low, high = (int(array.min()), int(array.max())) if array.size else (0, 0)
        if low < 0 or high > 255:
            d.fail("threshold", f"returned integers from {low} to {high} for lines.png; the "
                   "handout asks for 0 (black) and 1 or 255 (white)", ["lines.png"])
            return None
        # Integers 0/1 are H̃ itself (white = 1), integers up to 255 are pixel values.
        array = array.astype(np.float64) if high <= 1 else array.astype(np.uint8)
    return array


def _note_inverted(d):
    np = d.np
    from PIL import Image

    with Image.open(f"{d.outdir}/lines.png") as img:
        pixels = np.asarray(img.convert("L"))
    dark = float(np.mean(pixels < 128)) if pixels.size else 0.0
    if dark > 0.5:
        d.note("lines.png", f"lines.png is {100 * dark:.0f} % black: it looks like the line mask "
                            "(1/True on lines); the handout asks for the drawing H̃, 0 (black) on "
                            "lines and 1 or 255 (white) elsewhere.")
