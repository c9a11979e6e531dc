//! Cage deformation: bind points to a control shape once, then move the shape's vertices.

use crate::batch::evaluate_batch;
use crate::coordinates::BarycentricCoordinates;
use crate::error::EvalError;
use crate::{Point, Real};

/// Points bound to a control shape by their barycentric coordinates (computed once, for any
/// construction of the crate). Deforming is then a matrix product: the new position of point
/// `i` is `sum_v lambda_v(x_i) P'_v` for new vertex positions `P'`, at cost O(points x
/// vertices) with no geometry recomputed.
///
/// Linear precision makes the rest pose map every point to itself, and an affine motion of the
/// cage move every point by that motion.
#[derive(Clone, Debug)]
pub struct Binding<T: Real> {
    vertex_count: usize,
    /// Row-major, one row of coordinates per bound point.
    coordinates: Vec<T>,
    /// For a binding made [`with_gradients`](Binding::with_gradients): per bound point and
    /// vertex, `d lambda_v / d x_k` for `k < dimension`.
    gradients: Vec<T>,
    dimension: usize,
}

impl<T: Real> Binding<T> {
    /// Binds `points` to the shape of `coords`. Fails with the first point's evaluation error.
    pub fn new<const N: usize, C>(coords: &C, points: &[Point<T, N>]) -> Result<Self, EvalError>
    where
        C: BarycentricCoordinates<T, N> + ?Sized,
    {
        let vertex_count = coords.vertex_count();
        let mut coordinates = vec![T::zero(); points.len() * vertex_count];
        evaluate_batch(coords, points, &mut coordinates)?;
        Ok(Self {
            vertex_count,
            coordinates,
            gradients: Vec::new(),
            dimension: 0,
        })
    }

    /// Binds `points` with the coordinates' gradients too, so that
    /// [`jacobians`](Binding::jacobians) can give the deformation's Jacobian at every bound
    /// point. Fails with the first point's error of
    /// [`evaluate_with_gradients`](BarycentricCoordinates::evaluate_with_gradients) (e.g. a
    /// point on the cage's boundary, where gradients are not evaluated).
    pub fn with_gradients<const N: usize, C>(
        coords: &C,
        points: &[Point<T, N>],
    ) -> Result<Self, EvalError>
    where
        C: BarycentricCoordinates<T, N> + ?Sized,
    {
        let vertex_count = coords.vertex_count();
        let mut coordinates = vec![T::zero(); points.len() * vertex_count];
        let mut gradients = vec![T::zero(); points.len() * vertex_count * N];
        crate::batch::gradient_batch(coords, points, &mut coordinates, &mut gradients)?;
        Ok(Self {
            vertex_count,
            coordinates,
            gradients,
            dimension: N,
        })
    }

    /// [`Binding::with_gradients`] on all cores (rayon): the same values, bit for bit.
    #[cfg(feature = "rayon")]
    pub fn par_with_gradients<const N: usize, C>(
        coords: &C,
        points: &[Point<T, N>],
    ) -> Result<Self, EvalError>
    where
        T: Send + Sync,
        C: BarycentricCoordinates<T, N> + Sync + ?Sized,
    {
        let vertex_count = coords.vertex_count();
        let mut coordinates = vec![T::zero(); points.len() * vertex_count];
        let mut gradients = vec![T::zero(); points.len() * vertex_count * N];
        crate::batch::par_gradient_batch(coords, points, &mut coordinates, &mut gradients)?;
        Ok(Self {
            vertex_count,
            coordinates,
            gradients,
            dimension: N,
        })
    }

    /// [`Binding::new`] on all cores (rayon): the same coordinates, bit for bit.
    #[cfg(feature = "rayon")]
    pub fn par_new<const N: usize, C>(coords: &C, points: &[Point<T, N>]) -> Result<Self, EvalError>
    where
        T: Send + Sync,
        C: BarycentricCoordinates<T, N> + Sync + ?Sized,
    {
        let vertex_count = coords.vertex_count();
        let mut coordinates = vec![T::zero(); points.len() * vertex_count];
        crate::batch::par_evaluate_batch(coords, points, &mut coordinates)?;
        Ok(Self {
            vertex_count,
            coordinates,
            gradients: Vec::new(),
            dimension: 0,
        })
    }

    /// The number of bound points.
    pub fn len(&self) -> usize {
        self.coordinates
            .len()
            .checked_div(self.vertex_count)
            .unwrap_or(0)
    }
    /// Whether no points are bound.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The coordinates of bound point `i` (one per cage vertex), if it exists.
    pub fn coordinates(&self, i: usize) -> Option<&[T]> {
        let n = self.vertex_count;
        self.coordinates.get(i * n..(i + 1) * n)
    }

    /// The bound points for the cage vertices at `cage` (one position per vertex, in vertex
    /// order), written into `out` (one per bound point). Fails with
    /// [`EvalError::BufferLength`] if either length is wrong.
    pub fn deform_into<const N: usize>(
        &self,
        cage: &[Point<T, N>],
        out: &mut [Point<T, N>],
    ) -> Result<(), EvalError> {
        if cage.len() != self.vertex_count {
            return Err(EvalError::BufferLength {
                expected: self.vertex_count,
                found: cage.len(),
            });
        }
        if out.len() != self.len() {
            return Err(EvalError::BufferLength {
                expected: self.len(),
                found: out.len(),
            });
        }
        if self.vertex_count == 0 {
            return Ok(());
        }
        for (y, row) in out
            .iter_mut()
            .zip(self.coordinates.chunks_exact(self.vertex_count))
        {
            *y = Self::combine(row, cage);
        }
        Ok(())
    }

    /// [`Binding::deform_into`] on all cores (rayon): the same positions, bit for bit.
    #[cfg(feature = "rayon")]
    pub fn par_deform_into<const N: usize>(
        &self,
        cage: &[Point<T, N>],
        out: &mut [Point<T, N>],
    ) -> Result<(), EvalError>
    where
        T: Send + Sync,
    {
        use rayon::prelude::*;
        if cage.len() != self.vertex_count || out.len() != self.len() || self.vertex_count == 0 {
            // The lengths are wrong or there is nothing to do: as the sequential version.
            return self.deform_into(cage, out);
        }
        out.par_iter_mut()
            .zip(self.coordinates.par_chunks_exact(self.vertex_count))
            .with_min_len(crate::tolerance::PARALLEL_MIN_DEFORM)
            .for_each(|(y, row)| *y = Self::combine(row, cage));
        Ok(())
    }

    /// `sum_v lambda_v P'_v` for one bound point.
    #[inline]
    fn combine<const N: usize>(row: &[T], cage: &[Point<T, N>]) -> Point<T, N> {
        let mut p = Point::<T, N>::zeros();
        for (l, v) in row.iter().zip(cage) {
            p += v * *l;
        }
        p
    }

    /// Whether the binding carries the coordinates' gradients (made with
    /// [`with_gradients`](Binding::with_gradients)).
    pub fn has_gradients(&self) -> bool {
        self.dimension != 0
    }

    /// The Jacobian `J = sum_v P'_v (grad lambda_v)^T` of the deformation map at every bound
    /// point, for the cage vertices at `cage`, written into `out` (one `N x N` matrix per bound
    /// point: `J[(j, k)] = d y_j / d x_k`). Carry normals with the inverse transpose of `J`.
    ///
    /// Fails with [`EvalError::NoGradients`] if the binding was made without gradients (or in
    /// another dimension), and [`EvalError::BufferLength`] for wrong lengths.
    pub fn jacobians_into<const N: usize>(
        &self,
        cage: &[Point<T, N>],
        out: &mut [nalgebra::SMatrix<T, N, N>],
    ) -> Result<(), EvalError> {
        self.check_jacobians::<N>(cage, out.len())?;
        let n = self.vertex_count;
        if n == 0 {
            return Ok(());
        }
        for (j, grads) in out.iter_mut().zip(self.gradients.chunks_exact(n * N)) {
            *j = Self::jacobian(grads, cage);
        }
        Ok(())
    }

    /// [`Binding::jacobians_into`] on all cores (rayon): the same matrices, bit for bit.
    #[cfg(feature = "rayon")]
    pub fn par_jacobians_into<const N: usize>(
        &self,
        cage: &[Point<T, N>],
        out: &mut [nalgebra::SMatrix<T, N, N>],
    ) -> Result<(), EvalError>
    where
        T: Send + Sync,
    {
        use rayon::prelude::*;
        self.check_jacobians::<N>(cage, out.len())?;
        let n = self.vertex_count;
        if n == 0 {
            return Ok(());
        }
        out.par_iter_mut()
            .zip(self.gradients.par_chunks_exact(n * N))
            .with_min_len(crate::tolerance::PARALLEL_MIN_DEFORM)
            .for_each(|(j, grads)| *j = Self::jacobian(grads, cage));
        Ok(())
    }

    /// The Jacobians of [`Binding::jacobians_into`] in a new vector.
    pub fn jacobians<const N: usize>(
        &self,
        cage: &[Point<T, N>],
    ) -> Result<Vec<nalgebra::SMatrix<T, N, N>>, EvalError> {
        let mut out = vec![nalgebra::SMatrix::<T, N, N>::zeros(); self.len()];
        self.jacobians_into(cage, &mut out)?;
        Ok(out)
    }

    fn check_jacobians<const N: usize>(
        &self,
        cage: &[Point<T, N>],
        len: usize,
    ) -> Result<(), EvalError> {
        if self.dimension != N {
            return Err(EvalError::NoGradients);
        }
        if cage.len() != self.vertex_count {
            return Err(EvalError::BufferLength {
                expected: self.vertex_count,
                found: cage.len(),
            });
        }
        if len != self.len() {
            return Err(EvalError::BufferLength {
                expected: self.len(),
                found: len,
            });
        }
        Ok(())
    }

    /// `sum_v P'_v (grad lambda_v)^T` for one bound point (its gradients, `n x N`).
    #[inline]
    fn jacobian<const N: usize>(grads: &[T], cage: &[Point<T, N>]) -> nalgebra::SMatrix<T, N, N> {
        let mut j = nalgebra::SMatrix::<T, N, N>::zeros();
        for (p, g) in cage.iter().zip(grads.chunks_exact(N)) {
            for k in 0..N {
                for r in 0..N {
                    j[(r, k)] += p[r] * g[k];
                }
            }
        }
        j
    }

    /// The bound points for the cage vertices at `cage`, in a new vector.
    pub fn deform<const N: usize>(
        &self,
        cage: &[Point<T, N>],
    ) -> Result<Vec<Point<T, N>>, EvalError> {
        let mut out = vec![Point::<T, N>::zeros(); self.len()];
        self.deform_into(cage, &mut out)?;
        Ok(out)
    }
}
