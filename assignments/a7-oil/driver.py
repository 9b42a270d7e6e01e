"""A7 driver: calls the handout's functions ("What you write") on one photo and writes the files
of "Files to submit". Run by `npar-grade a7 --python my_module.py` or
`python -m npar_toolkit.drive a7 my_module.py PHOTO OUTDIR` (see `npar_toolkit/drive.py`).

    height_field(strokes, height_map, opacity_map, shape, height_scale=) -> height.npy
    normals(height)                                                     -> normals.npy
    relief(painting, normals, light, ambient=, diffuse=, specular=, shininess=) -> relief.png

Inputs are the handed-out files (strokes.json's stroke list, the brush maps and painting.png
as `png / 255`) and the photo's params.json values. Each function gets what the previous one
saved, so one mistake costs one check:

- `height_field` failed: `normals` gets a stand-in height field, the gray of painting.png
  (times height_scale; not the canonical one, which the handout does not give), so
  `normals.unit` and `relief.shading` (both measured on the student's own normals and
  relief) still count; `normals.from_height` needs the student's height.npy and
  `relief.ssim` the right heights, so those are lost with height.error. Notes say so.
- `normals` failed: `relief` gets the normals of the student's height field by the handout's
  formula (Sec. 4: normalize(-Gx/8, -Gy/8, 1), Sobel, replicated border), with a note.
- `relief` always gets unit normals: normals that are not unit length (normals.unit's loss)
  are normalised first, as the grader does before re-shading them (with a note).

Arrays that only fit the photo transposed ((W, H) instead of (H, W)) or channels first
((3, H, W)) are refused and named, never swapped.
"""

# The handed-out files this driver reads (assignment.toml [fixtures] handout).
HANDOUT = ["strokes.json", "painting.png", "height_map.png", "opacity_map.png"]

LIGHT = [-1.0, -1.0, 2.0]
SHADING = {"ambient": 0.25, "diffuse": 0.9, "specular": 0.3, "shininess": 20.0}
# |length - 1| beyond which a normal counts as not unit (normals.unit's tolerance).
UNIT_TOLERANCE = 1e-3


def _number(d, name, default):
    try:
        return float(d.params.get(name, default))
    except (TypeError, ValueError):
        return float(default)


def _light(d):
    value = d.params.get("light", LIGHT)
    try:
        light = [float(v) for v in value]
    except (TypeError, ValueError):
        return list(LIGHT)
    return light if len(light) == 3 else list(LIGHT)


def _shape_problem(np, array, expected, what):
    """None when `array.shape == expected`, else a message naming what was returned."""
    shape = tuple(array.shape)
    if shape == expected:
        return None
    h, w = expected[0], expected[1]
    rest = expected[2:]
    text = f"returned an array of shape {shape}; the handout asks for {what} = {expected}"
    if h != w and shape == (w, h) + rest:
        text += (" (it looks transposed: (width, height); rows are y, columns x, and "
                 "shape = (H, W) = (rows, columns))")
    elif rest == (3,) and shape == (3, h, w):
        text += " (channels first; the handout asks for channels last, (H, W, 3))"
    return text


def _array(d, function, value, expected, what, name):
    """The float64 array of `function`'s value when it has the shape `expected`, else None
    (after `d.fail` naming what was returned); None too when the call failed."""
    np = d.np
    if not d.ok(value):
        return None
    if value is None:
        d.fail(function, f"returned None; the handout asks for a {what} array", [name])
        return None
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        d.fail(function, f"returned {type(value).__name__}, not a numeric {what} array: "
               f"{' '.join(str(e).split())[:200]}", [name])
        return None
    problem = _shape_problem(np, array, expected, what)
    if problem:
        d.fail(function, problem, [name])
        return None
    return array


def _sobel_normals(np, height):
    """The handout's Sec. 4 formula: normalize(-Gx/8, -Gy/8, 1), Sobel with a replicated
    border, x right, y down (a stand-in when the student's `normals` failed)."""
    p = np.pad(height, 1, mode="edge")
    gx = (p[:-2, 2:] + 2 * p[1:-1, 2:] + p[2:, 2:]) - (p[:-2, :-2] + 2 * p[1:-1, :-2] + p[2:, :-2])
    gy = (p[2:, :-2] + 2 * p[2:, 1:-1] + p[2:, 2:]) - (p[:-2, :-2] + 2 * p[:-2, 1:-1] + p[:-2, 2:])
    n = np.stack([-gx / 8.0, -gy / 8.0, np.ones_like(height)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def drive(d):
    np = d.np
    painting = d.read_png("painting.png", "RGB")
    shape = tuple(d.rgb().shape[:2])
    strokes = d.read_json("strokes.json")
    stroke_list = strokes.get("strokes", []) if isinstance(strokes, dict) else strokes
    height_map = d.read_png("height_map.png", "L")
    opacity_map = d.read_png("opacity_map.png", "L")
    scale = _number(d, "height_scale", 1.0)

    # 1. Height field (Sec. 3, Eq. 1).
    height = None
    value = d.call("height_field", stroke_list, height_map.copy(), opacity_map.copy(), shape,
                   height_scale=scale, files=["height.npy"])
    array = _array(d, "height_field", value, shape, "(H, W)", "height.npy")
    if array is not None and d.save_npy("height.npy", array, "height_field", ndim=2):
        height = np.load(f"{d.outdir}/height.npy")
    stand_in = height is None
    if stand_in:
        weights = [0.298936021293775, 0.587043074451121, 0.114020904255103]
        height = scale * np.round((painting * 255.0) @ weights) / 255.0

    # 2. Normals (Sec. 4).
    normals = None
    value = d.call("normals", height.copy(), files=["normals.npy"])
    array = _array(d, "normals", value, shape + (3,), "(H, W, 3)", "normals.npy")
    if array is not None and d.save_npy("normals.npy", array, "normals", ndim=3):
        normals = np.load(f"{d.outdir}/normals.npy")
        if stand_in:
            d.note("normals.npy", "a7.height_field failed, so the driver called a7.normals on "
                   "a stand-in height field (the gray of painting.png); normals.from_height "
                   "needs your height.npy.")
    relief_note = []
    if normals is None:
        normals = _sobel_normals(np, height)
        relief_note.append("a7.normals failed, so the driver called a7.relief with the normals "
                           "of the handout's formula (Sec. 4).")
    else:
        length = np.linalg.norm(normals, axis=-1, keepdims=True)
        off = np.abs(length - 1.0) > UNIT_TOLERANCE
        if np.any(off):
            normals = np.where(length > 0, normals / np.where(length > 0, length, 1.0), normals)
            relief_note.append(f"{float(np.mean(off)):.3g} of the normals from a7.normals are "
                               "not unit length; the driver normalised them before calling "
                               "a7.relief (the grader re-shades them normalised too).")
    if stand_in:
        relief_note.append("Its normals come from a stand-in height field (a7.height_field "
                           "failed), so relief.ssim compares a relief of other heights with "
                           "the canonical one.")

    # 3. Phong shading of the painting with the normals (bump mapping).
    kw = {name: _number(d, name, default) for name, default in SHADING.items()}
    value = d.call("relief", painting.copy(), normals.copy(), np.array(_light(d)),
                   files=["relief.png"], **kw)
    if d.ok(value) and value is None:
        d.fail("relief", "returned None; the handout asks for an (H, W, 3) image", ["relief.png"])
    elif d.ok(value):
        try:
            array = np.asarray(value)
            if array.dtype == object:
                raise TypeError("an object array")
        except (TypeError, ValueError) as e:
            d.fail("relief", f"returned {type(value).__name__}, not an (H, W, 3) image: "
                   f"{' '.join(str(e).split())[:200]}", ["relief.png"])
            return
        rgba = array.ndim == 3 and tuple(array.shape[:2]) == shape and array.shape[2] == 4
        problem = None if rgba else _shape_problem(np, array, shape + (3,), "(H, W, 3)")
        if problem:
            d.fail("relief", problem, ["relief.png"])
        elif d.save_png("relief.png", array, "relief", mode="RGB") and relief_note:
            d.note("relief.png", " ".join(relief_note))
