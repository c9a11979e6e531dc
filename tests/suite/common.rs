//! Shapes of every topology, and checks shared by the tests.
#![allow(dead_code)]

use gbc::{BarycentricCoordinates, Point, Real, Workspace};

/// The crate's deterministic generator (SplitMix64), for shapes and points outside proptest.
pub use gbc::shapes::SplitMix64 as Rng;

/// Random points for the tests.
pub trait RandomPoints {
    /// Uniform in `[-r, r)^N`.
    fn point<const N: usize>(&mut self, r: f64) -> Point<f64, N>;
    /// A random unit vector.
    fn unit<const N: usize>(&mut self) -> Point<f64, N>;
}

impl RandomPoints for Rng {
    fn point<const N: usize>(&mut self, r: f64) -> Point<f64, N> {
        Point::from_fn(|_, _| self.uniform(-r, r))
    }
    fn unit<const N: usize>(&mut self) -> Point<f64, N> {
        loop {
            let p = self.point::<N>(1.0);
            let n = p.norm();
            if n > 0.1 && n <= 1.0 {
                return p / n;
            }
        }
    }
}

/// Perturbs every vertex by up to `amount` in each coordinate.
pub fn perturb<const N: usize>(
    v: &[Point<f64, N>],
    rng: &mut Rng,
    amount: f64,
) -> Vec<Point<f64, N>> {
    v.iter().map(|p| p + rng.point::<N>(amount)).collect()
}

pub fn regular_polygon(n: usize, radius: f64) -> Vec<Point<f64, 2>> {
    gbc::shapes::regular_polygon(n, radius)
}

pub fn star_polygon(n: usize) -> Vec<Point<f64, 2>> {
    gbc::shapes::star_polygon(n, 1.0, 0.5)
}

/// The skeleton of Figure 4 (0-based): vertices and its edge list, and the closed walk around it.
pub fn skeleton() -> (Vec<Point<f64, 2>>, Vec<[usize; 2]>, Vec<usize>) {
    let v = vec![
        Point::from([-1.0, 0.9]),  // 0: P1 (left arm end)
        Point::from([0.0, 0.5]),   // 1: P2 (shoulder)
        Point::from([0.0, -0.2]),  // 2: P3 (spine)
        Point::from([0.0, -0.8]),  // 3: P4 (hip)
        Point::from([0.6, -1.6]),  // 4: P5 (right leg)
        Point::from([-0.6, -1.6]), // 5: P6 (left leg)
        Point::from([1.0, 0.9]),   // 6: P7 (right arm end)
    ];
    let edges = vec![[0, 1], [1, 6], [1, 2], [2, 3], [3, 5], [3, 4]];
    // The walk of Figure 4, P1,P2,P7,P2,P3,P4,P6,P4,P5,P4,P3,P2 (0-based).
    let walk = vec![0, 1, 6, 1, 2, 3, 5, 3, 4, 3, 2, 1];
    (v, edges, walk)
}

/// Figure 6: two components, one with a cycle and a branching vertex.
pub fn graph() -> (Vec<Point<f64, 2>>, Vec<[usize; 2]>) {
    let v = vec![
        Point::from([0.0, 0.0]),
        Point::from([1.0, 0.1]),
        Point::from([1.2, 1.0]),
        Point::from([0.1, 0.9]),
        Point::from([1.9, 1.6]),
        Point::from([-0.5, 1.7]),
        Point::from([3.0, 0.0]),
        Point::from([3.5, 0.8]),
        Point::from([4.0, -0.2]),
    ];
    let e = vec![
        [0, 1],
        [1, 2],
        [2, 3],
        [3, 0],
        [2, 4],
        [3, 5],
        [6, 7],
        [7, 8],
    ];
    (v, e)
}

pub fn octahedron() -> (Vec<Point<f64, 3>>, Vec<[usize; 3]>) {
    cross_polytope::<3>()
}

/// A closed non-convex triangle mesh: a cube boundary (12 triangles) with the top pushed in.
pub fn dented_cube() -> (Vec<Point<f64, 3>>, Vec<[usize; 3]>) {
    let mut v = Vec::new();
    for i in 0..8 {
        v.push(Point::<f64, 3>::new(
            (i & 1) as f64,
            ((i >> 1) & 1) as f64,
            ((i >> 2) & 1) as f64,
        ));
    }
    v.push(Point::from([0.5, 0.5, 0.4])); // 8: dent in the top face
    let f = vec![
        [0, 2, 1],
        [1, 2, 3], // bottom z=0
        [0, 1, 5],
        [0, 5, 4], // y=0
        [2, 6, 7],
        [2, 7, 3], // y=1
        [0, 4, 6],
        [0, 6, 2], // x=0
        [1, 3, 7],
        [1, 7, 5], // x=1
        [4, 5, 8],
        [5, 7, 8],
        [7, 6, 8],
        [6, 4, 8], // top, dented
    ];
    (v, f)
}

/// An open sheet: a 3 x 3 grid of squares, each split in two, slightly bent.
pub fn open_sheet() -> (Vec<Point<f64, 3>>, Vec<[usize; 3]>) {
    let mut v = Vec::new();
    for j in 0..4 {
        for i in 0..4 {
            let (x, y) = (i as f64 / 3.0, j as f64 / 3.0);
            v.push(Point::<f64, 3>::new(x, y, 0.3 * (x - 0.5) * (y - 0.4)));
        }
    }
    let mut f = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            let a = j * 4 + i;
            f.push([a, a + 1, a + 5]);
            f.push([a, a + 5, a + 4]);
        }
    }
    (v, f)
}

/// A non-manifold sheet (Figure 11's kind): three fins on one edge, plus a tail.
pub fn nonmanifold_sheet() -> (Vec<Point<f64, 3>>, Vec<[usize; 3]>) {
    let v = vec![
        Point::from([0.0, 0.0, -1.0]),
        Point::from([0.0, 0.0, 1.0]),
        Point::from([1.0, 0.0, 0.0]),
        Point::from([-0.5, 0.86, 0.1]),
        Point::from([-0.5, -0.86, -0.1]),
        Point::from([1.5, 0.3, 1.0]),
    ];
    let f = vec![[0, 1, 2], [0, 1, 3], [0, 1, 4], [1, 2, 5]];
    (v, f)
}

/// The boundary of an N-simplex: vertices 0 and e_i, facets omitting one vertex each.
pub fn simplex_boundary<const N: usize>() -> (Vec<Point<f64, N>>, Vec<[usize; N]>) {
    gbc::shapes::simplex_boundary()
}

/// The boundary of the N-dimensional cross-polytope: vertices +-e_i, 2^N facets.
pub fn cross_polytope<const N: usize>() -> (Vec<Point<f64, N>>, Vec<[usize; N]>) {
    gbc::shapes::cross_polytope()
}

/// An open complex: the cross-polytope boundary with the facets of one orthant-pair removed.
pub fn open_cross_polytope<const N: usize>() -> (Vec<Point<f64, N>>, Vec<[usize; N]>) {
    let (v, mut f) = cross_polytope::<N>();
    f.retain(|facet| !(facet[0] == 0 && facet[1] == 2));
    (v, f)
}

/// Largest deviation from partition of unity and linear precision at `x`, scaled as in MATH.md.
pub fn property_error<T: Real, const N: usize, C: BarycentricCoordinates<T, N> + ?Sized>(
    coords: &C,
    vertices: &[Point<T, N>],
    x: &Point<T, N>,
) -> f64 {
    let mut ws = Workspace::new();
    let mut l = vec![T::zero(); coords.vertex_count()];
    coords.evaluate(x, &mut ws, &mut l).expect("evaluation");
    let to = |t: T| -> f64 { nalgebra::try_convert(t).expect("f64") };
    let scale = l.iter().fold(1.0f64, |m, v| m.max(to(*v).abs()));
    let sum: f64 = l.iter().map(|v| to(*v)).sum();
    let mut y = Point::<f64, N>::zeros();
    let mut xs = Point::<f64, N>::zeros();
    for (i, v) in vertices.iter().enumerate() {
        for k in 0..N {
            y[k] += to(l[i]) * to(v[k]);
        }
    }
    for k in 0..N {
        xs[k] = to(x[k]);
    }
    let size = vertices.iter().fold(1.0f64, |m, v| m.max(to(v.norm())));
    let lin = (y - xs).norm() / (size * scale.max(xs.norm() / size));
    assert!(
        l.iter().all(|v| v.is_finite()),
        "non-finite coordinate at {x:?}"
    );
    ((sum - 1.0).abs() / scale).max(lin)
}

pub fn eval<C: BarycentricCoordinates<f64, N> + ?Sized, const N: usize>(
    c: &C,
    x: Point<f64, N>,
) -> Vec<f64> {
    c.coordinates(&x).expect("evaluation")
}

pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

pub fn to_f32<const N: usize>(v: &[Point<f64, N>]) -> Vec<Point<f32, N>> {
    v.iter().map(|p| p.map(|c| c as f32)).collect()
}
