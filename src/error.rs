//! Typed errors: what is wrong with an input, and where.

use std::fmt;

/// Why a control shape or a set of coordinates could not be built.
///
/// Every variant names the offending vertex, facet or pair (indices into the input), so that
/// the message says what to fix.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeError {
    /// The ambient dimension `N` is below 2.
    UnsupportedDimension {
        /// The dimension that was asked for.
        dimension: usize,
    },
    /// The shape has no facets.
    NoFacets,
    /// A vertex has a NaN or infinite coordinate.
    NonFiniteVertex {
        /// Index of the vertex.
        vertex: usize,
    },
    /// A facet refers to a vertex index that does not exist.
    VertexOutOfRange {
        /// Index of the facet.
        facet: usize,
        /// The index it refers to.
        index: usize,
        /// The number of vertices.
        vertex_count: usize,
    },
    /// A facet lists the same vertex twice.
    RepeatedVertex {
        /// Index of the facet.
        facet: usize,
        /// The repeated vertex.
        vertex: usize,
    },
    /// A facet has zero (N-1)-volume: its vertices lie in a lower-dimensional flat.
    DegenerateFacet {
        /// Index of the facet.
        facet: usize,
    },
    /// Two facets around one ridge lie at the same angle (they coincide near the ridge), so the
    /// cyclic order around the ridge is not defined.
    CoincidentFacets {
        /// One facet.
        first: usize,
        /// The other facet.
        second: usize,
    },
    /// A facet shares no ridge with any other facet (a "segment soup"), so no pair contains it
    /// and the coordinates could not interpolate on it.
    IsolatedFacet {
        /// Index of the facet.
        facet: usize,
    },
    /// An explicit pair names two facets that do not share a ridge (N-1 vertices).
    NotAdjacent {
        /// Index of the pair in the list given.
        pair: usize,
        /// First facet of the pair.
        first: usize,
        /// Second facet of the pair.
        second: usize,
    },
    /// An explicit pair names a facet index that does not exist.
    FacetOutOfRange {
        /// Index of the pair in the list given.
        pair: usize,
        /// The facet index it refers to.
        facet: usize,
    },
    /// A closed walk (2D) has fewer than two positions, or two consecutive equal vertices.
    InvalidWalk {
        /// Position in the walk at fault.
        position: usize,
    },
    /// Every pair of facets is flat (zero N-volume): the vertices do not span `R^N`, and no
    /// coordinates exist.
    NotSpanning,
    /// The fall-off exponent `beta` is below 1 or not finite.
    InvalidBeta,
    /// A parameter of the weight function (such as `alpha`) is not finite.
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
    },
    /// A construction that needs a particular kind of shape (a strictly convex polygon, a closed
    /// mesh, ...) was given another one.
    UnsuitableShape {
        /// What is required, and what was found.
        reason: String,
    },
}

impl fmt::Display for ShapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use ShapeError::*;
        match self {
            UnsupportedDimension { dimension } => write!(
                f,
                "control shapes need an ambient dimension N >= 2, got N = {dimension}"
            ),
            NoFacets => write!(f, "the control shape has no facets"),
            NonFiniteVertex { vertex } => {
                write!(f, "vertex {vertex} has a NaN or infinite coordinate")
            }
            VertexOutOfRange {
                facet,
                index,
                vertex_count,
            } => write!(
                f,
                "facet {facet} refers to vertex {index}, but there are only {vertex_count} vertices"
            ),
            RepeatedVertex { facet, vertex } => {
                write!(f, "facet {facet} lists vertex {vertex} more than once")
            }
            DegenerateFacet { facet } => write!(
                f,
                "facet {facet} has zero volume (its vertices lie in a lower-dimensional flat)"
            ),
            CoincidentFacets { first, second } => write!(
                f,
                "facets {first} and {second} coincide around their common ridge, so they cannot be ordered around it"
            ),
            IsolatedFacet { facet } => write!(
                f,
                "facet {facet} shares no ridge with any other facet; every facet needs a neighbour"
            ),
            NotAdjacent {
                pair,
                first,
                second,
            } => write!(
                f,
                "pair {pair}: facets {first} and {second} do not share a ridge"
            ),
            FacetOutOfRange { pair, facet } => {
                write!(f, "pair {pair} refers to facet {facet}, which does not exist")
            }
            InvalidWalk { position } => write!(
                f,
                "the closed walk is invalid at position {position} (too short, or a vertex repeated consecutively)"
            ),
            NotSpanning => write!(
                f,
                "every pair of facets is flat: the vertices do not span the ambient space"
            ),
            InvalidBeta => write!(f, "beta must be finite and at least 1"),
            InvalidParameter { name } => write!(f, "parameter {name} must be finite"),
            UnsuitableShape { reason } => write!(f, "unsuitable control shape: {reason}"),
        }
    }
}

impl std::error::Error for ShapeError {}

/// Why coordinates could not be evaluated at a point.
#[derive(Clone, Debug, PartialEq)]
pub enum EvalError {
    /// The query point has a NaN or infinite coordinate (the crate never returns NaN; it reports
    /// this instead).
    NonFinitePoint {
        /// The axis whose coordinate is not finite.
        axis: usize,
    },
    /// The output buffer has the wrong length.
    BufferLength {
        /// The length needed (the number of vertices).
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A user-supplied weight function `c` returned a value that is not finite and positive.
    InvalidWeight {
        /// The pair (index into [`crate::ControlShape::pairs`]) it was evaluated for.
        pair: usize,
    },
    /// Homogeneous weights or gradients were asked for at a point on the boundary (a facet, or
    /// a vertex: the facet named has it), where the weights are infinite and the gradients are
    /// not evaluated (the normalized coordinates are still defined there).
    OnBoundary {
        /// The facet the point lies on.
        facet: usize,
    },
    /// Gradients were asked for with a custom weight function `c` given without its gradient
    /// (use [`crate::Weighting::custom_with_gradient`]).
    MissingWeightGradient,
    /// The construction does not provide gradients (a user's implementation of
    /// [`crate::BarycentricCoordinates`] that does not override
    /// [`evaluate_with_gradients`](crate::BarycentricCoordinates::evaluate_with_gradients)).
    NoGradients,
    /// The point lies where the construction has a pole or is undefined (e.g. Wachspress
    /// coordinates outside their polygon).
    Undefined,
    /// The point is so far from the shape that the computation would overflow.
    OutOfRange,
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use EvalError::*;
        match self {
            NonFinitePoint { axis } => {
                write!(
                    f,
                    "the query point has a NaN or infinite coordinate on axis {axis}"
                )
            }
            BufferLength { expected, found } => write!(
                f,
                "the output buffer has length {found}, but {expected} values are produced"
            ),
            InvalidWeight { pair } => write!(
                f,
                "the weight function returned a non-positive or non-finite value for pair {pair}"
            ),
            OnBoundary { facet } => write!(
                f,
                "the point lies on facet {facet}, where the homogeneous weights are infinite and \
                 the gradients are not evaluated"
            ),
            MissingWeightGradient => write!(
                f,
                "gradients need the gradient of the custom weight function \
                 (Weighting::custom_with_gradient)"
            ),
            NoGradients => write!(f, "this construction does not provide gradients"),
            Undefined => write!(f, "the coordinates are not defined at this point (a pole)"),
            OutOfRange => write!(
                f,
                "the point is too far from the shape for this scalar type"
            ),
        }
    }
}

impl std::error::Error for EvalError {}
