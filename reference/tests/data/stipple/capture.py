"""Captures per-pixel nearest-site labels and weighted centroids with SciPy, for the test
`stipple::sweep::tests::sweep_matches_scipy_ckdtree_labels_and_numpy_centroids`.

Sites: 60 uniform points (numpy default_rng(5)) on a 64 x 48 crop (rows 40..88, columns
100..164) of fixtures/inputs/chelsea.png; density rho = 1 - gray (the README's Conventions). Labels: the nearest
site of every pixel centre (c + 0.5, r + 0.5) by scipy.spatial.cKDTree (random float sites: no
ties); centroids: sum rho * centre / sum rho per label with numpy.bincount.

Run from the project root: python3 reference/tests/data/stipple/capture.py
"""
import numpy as np
from PIL import Image
from scipy.spatial import cKDTree

out = "reference/tests/data/stipple/"
rgb = np.asarray(Image.open("fixtures/inputs/chelsea.png").convert("RGB"), dtype=np.float64)
gray = np.round(rgb @ [0.298936021293775, 0.587043074451121, 0.114020904255103]) / 255
rho = 1.0 - gray[40:88, 100:164]
h, w = rho.shape
sites = np.random.default_rng(5).uniform([0, 0], [w, h], size=(60, 2))
yy, xx = np.mgrid[0:h, 0:w]
centres = np.stack([xx.ravel() + 0.5, yy.ravel() + 0.5], axis=1)
labels = cKDTree(sites).query(centres)[1].reshape(h, w).astype(np.int32)
mass = np.bincount(labels.ravel(), weights=rho.ravel(), minlength=len(sites))
mx = np.bincount(labels.ravel(), weights=(rho * (xx + 0.5)).ravel(), minlength=len(sites))
my = np.bincount(labels.ravel(), weights=(rho * (yy + 0.5)).ravel(), minlength=len(sites))
np.save(out + "density.npy", rho)
np.save(out + "sites.npy", sites)
np.save(out + "labels.npy", labels)
np.save(out + "centroids.npy", np.stack([mass, mx / mass, my / mass], axis=1))
