"""A7, one API error: `normals` raises. normals.npy is not written (normals.unit,
normals.from_height, relief.shading lose their points) and the driver shades the relief
with the handout's normals: one cause, one report row per photo."""

import numpy as np


def height_field(strokes, height_map, opacity_map, shape, height_scale=1.0):
    return np.zeros(shape)


def normals(height):
    raise ValueError("no normals")

def relief(painting, normals, light, ambient=0.25, diffuse=0.9, specular=0.3, shininess=20.0):
    L = np.asarray(light, dtype=float) / np.linalg.norm(light)
    nl = normals @ L
    rv = 2 * nl * normals[..., 2] - L[2]
    spec = np.where(nl > 0, specular * np.maximum(rv, 0) ** shininess, 0.0)
    out = (ambient + diffuse * np.maximum(nl, 0))[..., None] * painting + spec[..., None]
    return np.clip(out, 0, 1)
