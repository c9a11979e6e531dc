//! # gbc — generalized barycentric coordinates for simplicial control shapes
//!
//! `gbc` computes the family of barycentric coordinates of Yan & Schaefer,
//! *A Family of Barycentric Coordinates for Co-Dimension 1 Manifolds with Simplicial Facets*
//! (SGP 2019), for control shapes in `R^N` whose facets are `(N-1)`-simplices: polygons,
//! polylines, skeletons and graphs in 2D; open, closed and non-manifold triangle meshes in 3D;
//! simplicial complexes of co-dimension 1 in any dimension.
//!
//! ```
//! use gbc::{BarycentricCoordinates, ControlShape, YanSchaefer};
//!
//! // The unit square as a closed polygon.
//! let square = ControlShape::polygon([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]).unwrap();
//! let coords = YanSchaefer::standard(square).unwrap(); // c = 1, beta = 1
//! let lambda = coords.coordinates(&[0.25, 0.5].into()).unwrap();
//! // Partition of unity and linear precision.
//! assert!((lambda.iter().sum::<f64>() - 1.0).abs() < 1e-14);
//! let x: f64 = lambda[1] + lambda[2];
//! assert!((x - 0.25).abs() < 1e-14);
//! ```
//!
//! The crate is organised one module per idea:
//! - [`simplex`]: volumes and barycentric coordinates of simplices (the building block);
//! - [`ControlShape`] and [`FacetPair`]: vertices, facets and the pairs of facets that share a
//!   ridge (the pairing rules are documented on [`PairingRule`]);
//! - [`YanSchaefer`]: the coordinate family, with its weight function `c` ([`Weighting`]) and
//!   fall-off exponent `beta`;
//! - [`classic`]: Wachspress, mean value and discrete harmonic coordinates
//!   ([`FloaterHormannKos`], [`MeanValue2d`], [`MeanValue3d`]) behind the same interface;
//! - [`shapes`]: standard shapes made in code (regular and star polygons, icospheres,
//!   cross-polytopes, simplex boundaries);
//! - [`batch`]: many points at once, sequentially, streamed, or in parallel (feature `rayon`);
//! - [`Binding`]: cage deformation (bind points once, move the cage repeatedly);
//! - [`verify`]: the paper's formulas evaluated literally in double-double, and checks of its
//!   identities on your own shapes and points (worst residual, and where);
//! - [`BarycentricCoordinates`]: the interface that every construction implements, evaluated into
//!   caller-owned buffers with a reusable [`Workspace`].
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]

pub mod batch;
pub mod classic;
mod coordinates;
mod deform;
mod dual;
mod error;
mod family;
mod kernel;
mod lanes;
mod located;
mod num;
mod power;
mod shape;
pub mod shapes;
pub mod simplex;
mod tolerance;
pub mod verify;

pub use classic::{FloaterHormannKos, MeanValue2d, MeanValue3d};
pub use coordinates::{BarycentricCoordinates, Workspace};
pub use deform::Binding;
pub use error::{EvalError, ShapeError};
pub use family::{Weighting, YanSchaefer};
pub use shape::{ControlShape, FacetPair, PairingRule};

/// The scalar types the crate computes with: any [`nalgebra::RealField`] that is `Copy`
/// (`f32`, `f64`, and e.g. dual numbers from `num-dual`).
pub trait Real: nalgebra::RealField + Copy {}
impl<T: nalgebra::RealField + Copy> Real for T {}

/// A point (or vertex position) of `R^N`.
pub type Point<T, const N: usize> = nalgebra::SVector<T, N>;

/// Converts an `f64` constant to the scalar type.
#[inline]
pub(crate) fn cast<T: Real>(x: f64) -> T {
    nalgebra::convert(x)
}

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

/// The book's chapters: every Rust block is compiled and run by `cargo test --doc`.
#[cfg(doctest)]
mod book {
    macro_rules! chapter {
        ($name:ident, $file:literal) => {
            #[doc = include_str!(concat!("../book/src/", $file))]
            struct $name;
        };
    }
    chapter!(Introduction, "introduction.md");
    chapter!(Barycentric, "01-barycentric.md");
    chapter!(FloaterHormannKos, "02-fhk.md");
    chapter!(Construction2d, "03-construction-2d.md");
    chapter!(HigherDimensions, "04-higher-dimensions.md");
    chapter!(Blend, "05-blend.md");
    chapter!(Shapes, "06-shapes.md");
    chapter!(Numerics, "07-numerics.md");
    chapter!(Comparisons, "08-comparisons.md");
    chapter!(Using, "09-using.md");
    chapter!(Performance, "10-performance.md");
    chapter!(Properties, "11-properties.md");
    chapter!(Verify, "12-verify.md");
    chapter!(Solutions, "solutions.md");
}
