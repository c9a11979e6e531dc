//! Where a query point is, as a construction sees it: at a vertex, on a facet, or off the
//! boundary. Every construction's boundary test answers with a [`Location`] (after writing the
//! boundary coordinates), so the family and the classic coordinates say it the same way.

use crate::error::EvalError;

/// Where a query point is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Location {
    /// At vertex `i` (an index into the construction's vertices): the coordinates are the unit
    /// vector `e_i`.
    Vertex(usize),
    /// On facet `f` (an index into the construction's facets: a shape's facets, a polygon's
    /// edges `(i, i + 1)`, a mesh's triangles): the coordinates are the facet's barycentric
    /// coordinates.
    Facet(usize),
    /// Off the boundary: the coordinates come from the weights.
    Off,
}

impl Location {
    /// The error of [`crate::BarycentricCoordinates::weights`] for a point on the boundary
    /// (where the homogeneous weights are infinite): the facet it is on, or for a vertex the
    /// facet `facet_of(vertex)`. `None` off the boundary.
    pub(crate) fn boundary_error(self, facet_of: impl FnOnce(usize) -> usize) -> Option<EvalError> {
        match self {
            Location::Vertex(v) => Some(EvalError::OnBoundary { facet: facet_of(v) }),
            Location::Facet(facet) => Some(EvalError::OnBoundary { facet }),
            Location::Off => None,
        }
    }

    /// Whether the point is on the boundary (at a vertex or on a facet).
    pub(crate) fn on_boundary(self) -> bool {
        self != Location::Off
    }
}

/// Writes the unit coordinate of vertex `v` into `out`.
pub(crate) fn unit_coordinates<T: crate::Real>(out: &mut [T], v: usize) {
    out.iter_mut().for_each(|o| *o = T::zero());
    out[v] = T::one();
}
