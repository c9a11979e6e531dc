"""Control shapes made in code for the tests (no data files)."""

import itertools

import numpy as np


def star(n: int, outer: float = 1.0, inner: float = 0.5) -> np.ndarray:
    """A star polygon (concave for inner < outer): vertex k at angle 2 pi k / n."""
    t = 2 * np.pi * np.arange(n) / n
    r = np.where(np.arange(n) % 2 == 0, outer, inner)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def regular(n: int) -> np.ndarray:
    return star(n, 1.0, 1.0)


CONCAVE = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 0.4], [0.0, 1.0]])


def cross_polytope(N: int):
    """The boundary of the cross-polytope in N dimensions: vertices +-e_i, one facet per sign
    pattern, oriented outward."""
    V = np.vstack([np.eye(N), -np.eye(N)])
    F = []
    for signs in itertools.product([0, 1], repeat=N):
        facet = [axis + N * s for axis, s in enumerate(signs)]
        if sum(signs) % 2 == 1 and N >= 2:
            facet[0], facet[1] = facet[1], facet[0]
        F.append(facet)
    return V, np.array(F)


def tetrahedron():
    """The boundary of the unit 3-simplex, outward oriented."""
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return V, F


def box_points(rng: np.random.Generator, k: int, N: int, lo: float = -1.5, hi: float = 1.5):
    return rng.uniform(lo, hi, size=(k, N))
