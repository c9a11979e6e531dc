//! Every tolerance and cut-off of the crate, named, in one place, with where its value comes
//! from. Tolerances are relative: geometry is scaled by a power of two to unit size first
//! (`shape::power_of_two_scale`), so "eps" below is `T::default_epsilon()` (the unit
//! roundoff times two) in units of the shape's size.

use crate::{cast, Real};

/// The largest finite value of `T`: the start of a running minimum. (For a scalar type that
/// does not report one, `1 / eps^4`, far beyond any quantity the crate compares with it.)
#[inline]
pub(crate) fn largest_finite<T: Real>() -> T {
    T::max_value().unwrap_or_else(|| {
        let eps2 = T::default_epsilon() * T::default_epsilon();
        T::one() / (eps2 * eps2)
    })
}

/// `4 / largest finite`: the smallest normal number of `T` (to rounding). Below it a product
/// has lost digits (a subnormal result); 2D mean value coordinates check their weights'
/// denominators against it.
#[inline]
pub(crate) fn smallest_normal<T: Real>() -> T {
    cast::<T>(4.0) / largest_finite::<T>()
}

/// Where `sqrt(x^2 + y^2)` may be taken from the squares (3D mean value coordinates' `hypot`):
/// the larger of `|x|`, `|y|` between `2 sqrt(smallest normal)` and `sqrt(largest finite) / 4`,
/// so that its square is normal and the sum of both squares finite (about 3e-154 to 3e153 in
/// f64, 2e-19 to 5e18 in f32).
#[inline]
pub(crate) fn hypot_from_squares<T: Real>() -> (T, T) {
    (
        cast::<T>(2.0) * smallest_normal::<T>().sqrt(),
        largest_finite::<T>().sqrt() / cast::<T>(4.0),
    )
}

/// `eps^2`: a query point is **on a facet** (and gets the facet's barycentric coordinates)
/// where the facet's `d` is at most this (the family), or where the doubled area of the
/// triangle `(X, edge)` is at most this times the product of the distances to the edge's ends
/// (Floater–Hormann–Kós and 2D mean value coordinates). `d` grows like `h^2 / |e|` with the
/// distance `h` from the facet, so this snaps points within about `eps` of the size: the
/// rounding error of the facet's position itself.
#[inline]
pub(crate) fn on_facet<T: Real>() -> T {
    T::default_epsilon() * T::default_epsilon()
}

/// `1e-3` (a value of `d`, in units of the shape's size): a point with three or more facets
/// whose `d` is below this (next to a vertex in 3D and up, or a ridge with three or more
/// facets) gets its gradients by the form that stays accurate next to the boundary
/// (`family::gradient_near`). There several pairs dominate with log-gradients of about `1 / r`
/// at distance `r`, and the centred form loses about `0.02 eps / r` (measured: `5e-15` at
/// `1e-3`, `5e-13` at `1e-5`); next to one or two facets one pair dominates and the centred
/// form keeps its accuracy at any distance.
#[inline]
pub(crate) fn gradient_near<T: Real>() -> T {
    cast::<T>(1e-3)
}

/// `2e-2 min(max(1, beta), 3)` (a distance, in units of the shape's size): the generic path's
/// gradients at a point this close to a vertex take the form that stays accurate next to the
/// boundary (`family::gradient_near`), with every `d` measured from the vertex nearest to the
/// point; that form takes facets with `d` up to this into its face. (The 2D fast paths hand
/// points to it within [`gradient_near`] of a vertex.)
/// Measured from a fixed vertex of each facet, the facets' `d` are those of points that differ
/// by the rounding of `x - v` (about `eps` times the size); near a vertex, where the gradients
/// turn with the direction, that costs about `beta eps / r` at distance `r`: swept over 3D to 5D
/// shapes, up to `8e-14` at `5e-3` and `1.5e-13` at `1.5e-3` (`beta = 3`), `2e-14` at `5e-2`.
/// With the boundary's form from here, at most `3e-15` inside and `2e-14` just outside. (Capped
/// at `beta = 3`: for large `beta` it would take in most of the shape.)
#[inline]
pub(crate) fn gradient_near_vertex<T: Real>(beta: T) -> T {
    cast::<T>(2e-2) * beta.max(T::one()).min(cast::<T>(3.0))
}

/// `1e-6` (a value of `d`, in units of the shape's size): where some facet's `d` is at most
/// this, the family measures every height and in-plane distance from the vertex of its facet,
/// face or ridge nearest to the point (`YanSchaefer::per_point_local`) instead of from a fixed
/// vertex. Each is the same linear function from any vertex, but rounded to about `eps` times
/// the distance to the vertex it is measured from: from a far one, a point `1e-20` from a vertex
/// gets `d` of about `eps` for its facets (and, next to a ridge, heights inconsistent with the
/// ridge distances, whose quotient `h^2 / (rho + u)` then blows up). Fixed vertices keep full
/// accuracy beyond about `eps` from every ridge; the threshold is far above that, and far
/// below the distances of nearly every query (the block kernels hand such points back).
#[inline]
pub(crate) fn local_origins<T: Real>() -> T {
    cast::<T>(1e-6)
}

/// How many facets must be near (see [`gradient_near`]) for the boundary's form.
pub(crate) const GRADIENT_NEAR_FACETS: usize = 3;

/// `1e-100` (in units of the shape's size): the gradient at a point closer than this to a
/// vertex is evaluated at the point in the same direction at this distance. Near a vertex the
/// gradient depends on the direction and changes by about the distance, so the two differ by
/// about `1e-100`; closer in, the squares of the distances would underflow.
#[inline]
pub(crate) fn gradient_pull<T: Real>() -> T {
    cast::<T>(1e-100)
}

/// `4 N eps`: a facet pair whose kappa-free dihedral sine is at most this is **flat** and is
/// dropped (its simplex has no volume to blend). The sine is a ratio of volumes computed from
/// `N` factors of QR diagonals and a determinant of `N` columns, each with a relative error of
/// a few `eps`, so a flat pair's computed sine is within `4 N eps`.
#[inline]
pub(crate) fn flat_pair<T: Real>(n: usize) -> T {
    T::default_epsilon() * cast::<T>(4.0 * n as f64)
}

/// `16 N eps` (relative to the facet's longest edge): a facet whose QR factorization has a
/// diagonal entry this small is **degenerate** (zero `(N-1)`-volume) and rejected. Householder
/// QR is backward stable with an error of a small multiple of `N eps`; 16 leaves room for the
/// scaling of the edges.
#[inline]
pub(crate) fn degenerate_facet<T: Real>(n: usize) -> T {
    T::default_epsilon() * cast::<T>(16.0 * n as f64)
}

/// `64 eps` (radians): two facets around a ridge closer than this in angle **coincide** and
/// cannot be ordered (the pairing rule needs a strict angular order). The angles come from
/// `atan2` of projections onto an orthonormal frame (errors of a few `eps` each).
#[inline]
pub(crate) fn coincident_facets<T: Real>() -> T {
    T::default_epsilon() * cast::<T>(64.0)
}

/// `16 eps` (relative to the product of the two edge lengths): a polygon corner whose cross
/// product is this small is **not strictly convex** (Floater–Hormann–Kós needs strict
/// convexity): the rounding error of a cross product of scaled edges is a few `eps`.
#[inline]
pub(crate) fn convex_corner<T: Real>() -> T {
    T::default_epsilon() * cast::<T>(16.0)
}

/// `8 eps` (relative to `|normal| * size` of a triangle): a point whose determinant with a
/// triangle of a 3D mean value cage is this small lies **in the triangle's plane** (within the
/// rounding of the determinant's three products).
#[inline]
pub(crate) fn on_plane<T: Real>() -> T {
    T::default_epsilon() * cast::<T>(8.0)
}

/// `sqrt(1 / largest finite)`: the 2D fast paths of the family hand a point to the rescaled
/// generic evaluation when their (unrescaled) `W` is below this, before the products of weights
/// can underflow.
#[inline]
pub(crate) fn planar_underflow<T: Real>() -> T {
    (T::one() / largest_finite::<T>()).sqrt()
}

/// `sqrt(largest finite) / 16` (in units of the shape's size): the distance up to which the
/// family evaluates a point as it is (every square, product of two distances and sum of three
/// of them then stays finite). The 2D fast paths hand farther points (scaled coordinates
/// beyond this) to the generic path, which measures them in a unit of about their distance
/// (`YanSchaefer::far_factor`).
#[inline]
pub(crate) fn reach<T: Real>() -> T {
    largest_finite::<T>().sqrt() / cast::<T>(16.0)
}

/// `planar_underflow / eps`: the 2D fast paths take a shape only if every segment is at least
/// this long (in units of the shape's size), so that the squares of its lengths and of the
/// distances at which a point is still off the segment are normal numbers; a shape with
/// shorter segments (whose vertices span more than about `1e138` in `f64`) takes the generic
/// path.
#[inline]
pub(crate) fn planar_shortest_segment<T: Real>() -> T {
    planar_underflow::<T>() / T::default_epsilon()
}

/// `64`: integer exponents `beta` up to this are raised by `powi` (repeated multiplication,
/// faster than `powf` and as accurate for such small exponents); larger ones by `powf`.
pub(crate) const LARGEST_INTEGER_EXPONENT: i32 = 64;

/// `96` vertices: below this, the closed-polygon block kernel in `f32` beats the one-point ring
/// path (which vectorizes over the vertices); measured on an AVX2 machine, where `f32`'s four
/// lanes fill only half a register.
pub(crate) const RING_BLOCK_F32_VERTICES: usize = 96;

/// `64` vertices: the shortest rows for which the Floater–Hormann–Kós value kernel (Wachspress
/// and discrete harmonic coordinates) asks for their cache lines ahead
/// ([`crate::kernel::prefetch_rows`]). Measured at 32 vertices, where the prefetches cost 4 to
/// 6% of its time (its sweep is short, and its rows of 100 000 points nearly fit the caches),
/// at 128, where they changed nothing, and at 512, where they saved 10 to 19%; 64 itself lies
/// between, not measured.
pub(crate) const PREFETCH_FROM: usize = 64;

/// `16` vertices: the shortest rows that [`crate::kernel::scale_rows`] writes from tiles
/// transposed in registers (eight lanes of `f64`; the closed polygons' kernels; the
/// Floater–Hormann–Kós kernel from [`TRANSPOSE_LONG`]). Measured in
/// interleaved runs: at 8 vertices (one tile) the transposition was 2% slower, at 16 even, at
/// 32 and 48 it saved 4 to 8%, and from 128 more (with the prefetches, see
/// [`PREFETCH_FROM`]).
pub(crate) const TRANSPOSE_FROM: usize = 16;

/// `64` vertices: from here the Floater–Hormann–Kós kernel of eight lanes writes its rows
/// from transposed tiles, in a kernel of its own (`LongRows`, see
/// [`crate::kernel::scale_rows`]): 8 to 20% faster at 128 and 512 vertices; at 8 and 32 the
/// same code (in one kernel) was slower; 64 itself lies between, not measured.
pub(crate) const TRANSPOSE_LONG: usize = 64;

/// `16` points: [`crate::batch::for_each_row`] evaluates its stream in blocks of this many, so
/// the block kernels apply while the sink still sees rows one by one.
pub(crate) const STREAM_BLOCK: usize = 16;

/// `8` blocks per thread, `64..=4096` points per block: how
/// [`crate::batch::par_evaluate_batch`] splits its points (enough blocks to balance the threads,
/// each big enough that scheduling costs nothing next to the work).
#[cfg(feature = "rayon")]
pub(crate) const PARALLEL_BLOCKS_PER_THREAD: usize = 8;
/// The smallest parallel block (see [`PARALLEL_BLOCKS_PER_THREAD`]).
#[cfg(feature = "rayon")]
pub(crate) const PARALLEL_MIN_BLOCK: usize = 64;
/// The largest parallel block (see [`PARALLEL_BLOCKS_PER_THREAD`]).
#[cfg(feature = "rayon")]
pub(crate) const PARALLEL_MAX_BLOCK: usize = 4096;

/// `256` points: the smallest piece of work a thread takes in
/// [`crate::Binding::par_deform_into`] (a few microseconds of multiply-adds).
#[cfg(feature = "rayon")]
pub(crate) const PARALLEL_MIN_DEFORM: usize = 256;
