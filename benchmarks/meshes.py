"""The benchmark meshes, generated (deterministic, nothing downloaded)."""

from __future__ import annotations

import numpy as np
import trimesh


def noisy_sphere(subdivisions: int = 8, sigma: float = 0.0005, bumps: float = 0.05, seed: int = 0):
    """A subdivided unit icosphere, displaced along its normals by
    low-frequency bumps plus Gaussian noise of ``sigma``.

    ``subdivisions=8`` gives 1,310,720 faces.  Returns ``(vertices, faces)``
    as float64 / int64 arrays.
    """
    s = trimesh.creation.icosphere(subdivisions=subdivisions)
    V = np.array(s.vertices, dtype=np.float64)
    F = np.array(s.faces, dtype=np.int64)
    rng = np.random.default_rng(seed)
    x, y, z = V.T
    low = bumps * (np.sin(3 * x + 1.0) * np.cos(2 * y) + 0.5 * np.sin(4 * z + 2 * x))
    r = 1.0 + low + sigma * rng.standard_normal(len(V))
    return V * r[:, None], F


def rough_sphere(subdivisions: int = 8, seed: int = 1):
    """The rough variant: normal noise sigma 0.01 on the unit icosphere."""
    return noisy_sphere(subdivisions, sigma=0.01, bumps=0.0, seed=seed)


#: the intersection benchmark's spheres: (radius, centre), one object each
SPHERES = ((1.0, (0.0, 0.0, 0.0)), (0.8, (1.2, 0.0, 0.0)), (0.5, (0.3, 0.9, 0.2)))


def three_spheres(subdivisions: int = 7, sigma: float = 0.0005, seed: int = 0):
    """Three noisy icospheres that cross each other (``SPHERES``), each
    vertex moved by normal noise of ``sigma`` times its sphere's radius
    (one ``default_rng(seed)``, drawn sphere after sphere).

    ``subdivisions=7`` gives 3 x 327,680 = 983,040 faces.  Returns
    ``(vertices, faces, objects)``: float64, int64, and the sphere of each
    face (int64).
    """
    s = trimesh.creation.icosphere(subdivisions=subdivisions)
    V0 = np.array(s.vertices, dtype=np.float64)
    F0 = np.array(s.faces, dtype=np.int64)
    rng = np.random.default_rng(seed)
    Vs, Fs, Os = [], [], []
    for i, (r, c) in enumerate(SPHERES):
        Fs.append(F0 + len(V0) * i)
        Vs.append((V0 + rng.normal(0, sigma, V0.shape)) * r + np.asarray(c))
        Os.append(np.full(len(F0), i, np.int64))
    return np.vstack(Vs), np.vstack(Fs), np.concatenate(Os)
