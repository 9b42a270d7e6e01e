"""A7 test module for the driver (tests/programs/drive): `normals` and `relief` done right,
`height_field` with a deliberate mistake: it returns a (W, H) array (rows and columns
swapped), which the driver refuses as bad_result naming the transposition. The driver then
calls `normals` on its stand-in height field (the gray of painting.png), so normals.unit and
relief.shading still pass; height.npy is not written (height.error, normals.from_height)."""

import numpy as np


def height_field(strokes, height_map, opacity_map, shape, height_scale=1.0):
    return np.zeros((shape[1], shape[0]))


def normals(height):
    p = np.pad(height, 1, mode="edge")
    gx = (p[:-2, 2:] + 2 * p[1:-1, 2:] + p[2:, 2:]) - (p[:-2, :-2] + 2 * p[1:-1, :-2] + p[2:, :-2])
    gy = (p[2:, :-2] + 2 * p[2:, 1:-1] + p[2:, 2:]) - (p[:-2, :-2] + 2 * p[:-2, 1:-1] + p[:-2, 2:])
    n = np.stack([-gx / 8, -gy / 8, np.ones(gx.shape)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def relief(painting, normals, light, ambient=0.25, diffuse=0.9, specular=0.3, shininess=20.0):
    L = np.asarray(light, dtype=float) / np.linalg.norm(light)
    nl = normals @ L
    rv = 2 * nl * normals[..., 2] - L[2]
    spec = np.where(nl > 0, specular * np.maximum(rv, 0) ** shininess, 0.0)
    out = (ambient + diffuse * np.maximum(nl, 0))[..., None] * painting + spec[..., None]
    return np.clip(out, 0, 1)
