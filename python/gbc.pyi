"""Generalized barycentric coordinates in any dimension: the family of Yan & Schaefer (SGP 2019)
over polygons, polylines, skeletons, triangle meshes and simplicial complexes in 2 to 5
dimensions, and the classic mean value, Wachspress and discrete harmonic coordinates.

Arrays follow libigl's conventions: vertices ``V`` (n, N), facets ``F`` (m, N), query points
``X`` (k, N); ``coordinates(X)`` returns (k, n) and ``gradients(X)`` (k, n, N). The precision
follows the dtype of ``V`` (float32 computes in float32, any other real dtype in float64).
Batches run without the GIL on all cores, bit for bit as the Rust crate ``gbc``.
"""

from typing import Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

__version__: str

class ShapeError(ValueError):
    """A control shape or its parameters are invalid (the message names the vertex, facet,
    pair or walk position at fault), or an array describing the shape has the wrong shape."""

class EvaluationError(ValueError):
    """Coordinates could not be evaluated at a query point (a NaN or infinite coordinate, a
    pole, a point on the boundary for homogeneous weights or gradients, ...). The message names
    the row of X; the attribute ``row`` holds it. When the construction itself cannot do what
    was asked (it does not provide gradients), the message names the construction and ``row``
    is None."""

    row: Optional[int]

class BarycentricCoordinates:
    """Generalized barycentric coordinates over a control shape: the common base class of
    ``YanSchaefer``, ``MeanValue2d``, ``Wachspress``, ``DiscreteHarmonic`` and ``MeanValue3d``.

    The precision follows the dtype of the vertices ``V`` and the dimension N is ``V.shape[1]``
    (2 to 5). Query points ``X`` of shape (k, N) are converted to that precision; results have
    one row per point."""

    def coordinates(self, X: ArrayLike, *, threads: Optional[int] = None) -> NDArray[np.floating]:
        """The coordinates at each row of ``X`` (shape (k, N)) as a new (k, n) array: rows sum
        to 1 and ``coordinates(X) @ V == X``; on a facet, the facet's barycentric coordinates;
        at a vertex, the unit coordinate.

        ``threads=None`` uses all cores, ``threads=1`` runs sequentially; the results are the
        same bit for bit. Raises ``EvaluationError`` naming the first row that cannot be
        evaluated, ``ValueError`` for a wrong shape, ``TypeError`` for non-real input."""
    def weights(
        self, X: ArrayLike, *, threads: Optional[int] = None
    ) -> Tuple[NDArray[np.floating], NDArray[np.floating]]:
        """The homogeneous weights ``(w, W)`` at each row of ``X``: ``w`` of shape (k, n) and
        their sums ``W`` of shape (k,), with ``coordinates = w / W[:, None]``. Infinite on the
        boundary, and they can overflow next to it or far away: an ``EvaluationError`` naming
        the row (never a NaN or an infinity in the output)."""
    def gradients(self, X: ArrayLike, *, threads: Optional[int] = None) -> NDArray[np.floating]:
        """The gradients of the coordinates at each row of ``X`` as a new (k, n, N) array:
        ``G[i, v, j]`` is ``d lambda_v / d x_j`` at ``X[i]``; ``G.sum(axis=1) == 0`` and
        ``V.T @ G[i] == I``. On a facet or at a vertex (where the values snap to the
        boundary's): an ``EvaluationError`` naming the row and the facet. A construction without gradients
        raises ``EvaluationError`` naming it (``row`` is None). Same conversions, threads and
        other errors as ``coordinates``."""
    def coordinates_and_gradients(
        self, X: ArrayLike, *, threads: Optional[int] = None
    ) -> Tuple[NDArray[np.floating], NDArray[np.floating]]:
        """The coordinates (k, n) and their gradients (k, n, N) at each row of ``X`` in one
        pass, equal bit for bit to ``coordinates(X)`` and ``gradients(X)``."""
    @property
    def vertex_count(self) -> int:
        """The number of vertices n (the number of coordinates per point)."""
    @property
    def dim(self) -> int:
        """The dimension N (the number of columns of ``V`` and ``X``)."""
    @property
    def dtype(self) -> np.dtype:
        """The NumPy dtype of the results (float64 or float32, from the dtype of ``V``)."""

class YanSchaefer(BarycentricCoordinates):
    """The family of Yan & Schaefer (SGP 2019) over a control shape with simplicial facets, in
    2 to 5 dimensions.

    ``V`` (n, N) vertices, ``F`` (m, N) facets paired around each ridge by the cyclic rule;
    ``F=None`` in 2D is the closed polygon through ``V`` in order. ``beta >= 1`` is the fall-off
    exponent; ``alpha=None`` weights every pair by c = 1, ``alpha=a`` by
    c = |X - ridge centre|^a. Raises ``ShapeError`` naming the vertex, facet or pair at fault."""

    def __init__(
        self,
        V: ArrayLike,
        F: Optional[ArrayLike] = None,
        *,
        beta: float = 1.0,
        alpha: Optional[float] = None,
    ) -> None: ...
    @staticmethod
    def polyline(V: ArrayLike, *, beta: float = 1.0, alpha: Optional[float] = None) -> "YanSchaefer":
        """Coordinates over the open polyline through the 2-D vertices ``V`` in order."""
    @staticmethod
    def closed_walk(
        V: ArrayLike, walk: ArrayLike, *, beta: float = 1.0, alpha: Optional[float] = None
    ) -> "YanSchaefer":
        """Coordinates over the closed walk ``walk[0], ..., walk[-1], walk[0]`` through the 2-D
        vertices ``V`` (vertices may repeat: a skeleton tree is the walk around it)."""
    @staticmethod
    def with_pairs(
        V: ArrayLike,
        F: ArrayLike,
        pairs: ArrayLike,
        *,
        beta: float = 1.0,
        alpha: Optional[float] = None,
    ) -> "YanSchaefer":
        """Coordinates with an explicit list of facet pairs: ``pairs`` (p, 2) holds rows of
        ``F`` that share N - 1 vertices, each pair counted once."""
    @property
    def beta(self) -> float:
        """The fall-off exponent beta."""
    @property
    def alpha(self) -> Optional[float]:
        """The exponent of c = |X - ridge centre|^alpha, or None for c = 1."""

class MeanValue2d(BarycentricCoordinates):
    """Mean value coordinates of the closed polygon through the 2-D vertices ``V``, convex or
    not, on the whole plane."""

    def __init__(self, V: ArrayLike) -> None: ...

class Wachspress(BarycentricCoordinates):
    """Wachspress coordinates of the strictly convex polygon through the 2-D vertices ``V``
    (poles outside the polygon raise ``EvaluationError``)."""

    def __init__(self, V: ArrayLike) -> None: ...

class DiscreteHarmonic(BarycentricCoordinates):
    """Discrete harmonic coordinates of the strictly convex polygon through the 2-D vertices
    ``V`` (poles outside the polygon raise ``EvaluationError``)."""

    def __init__(self, V: ArrayLike) -> None: ...

class MeanValue3d(BarycentricCoordinates):
    """Mean value coordinates of a closed, consistently oriented triangle mesh: ``V`` (n, 3),
    ``F`` (m, 3)."""

    def __init__(self, V: ArrayLike, F: ArrayLike) -> None: ...

class Binding:
    """Points bound to a construction by their coordinates, for cage deformation:
    ``deform(V_new)`` moves point i to ``sum_v lambda_v(X[i]) V_new[v]``. With
    ``gradients=True`` it also holds the coordinates' gradients, and ``jacobians(V_new)`` gives
    the Jacobian of the deformation at every bound point."""

    def __init__(
        self,
        coords: BarycentricCoordinates,
        X: ArrayLike,
        *,
        gradients: bool = False,
        threads: Optional[int] = None,
    ) -> None: ...
    def deform(self, V_new: ArrayLike, *, threads: Optional[int] = None) -> NDArray[np.floating]:
        """The bound points for new cage vertex positions ``V_new`` (n, N): a new (k, N) array."""
    def jacobians(self, V_new: ArrayLike, *, threads: Optional[int] = None) -> NDArray[np.floating]:
        """The Jacobians of the deformation for new cage vertex positions ``V_new`` (n, N): a
        new (k, N, N) array, ``J[i] = sum_v V_new[v] (grad lambda_v(X[i]))^T``, so
        ``J[i, j, l] = d y_j / d x_l``; normals move with ``inv(J[i]).T``. Needs
        ``gradients=True`` (else ``ValueError``)."""
    @property
    def has_gradients(self) -> bool:
        """Whether the binding holds the gradients (made with ``gradients=True``)."""
    def __len__(self) -> int:
        """The number of bound points k."""
    @property
    def vertex_count(self) -> int:
        """The number of cage vertices n."""
    @property
    def dim(self) -> int:
        """The dimension N."""
    @property
    def dtype(self) -> np.dtype:
        """The NumPy dtype of the deformed points."""
