//! Standard control shapes generated in code: the benchmark workloads, the test shapes and the
//! figures' cages use these, so anyone can reproduce them exactly.

use crate::{cast, Point, Real};
use std::collections::HashMap;

/// SplitMix64 (Steele, Lea & Flood 2014), the small deterministic generator behind the
/// crate's fixed benchmark workloads and its tests' random shapes, so that anyone can reproduce
/// them exactly: `SplitMix64(seed)`, the state being the public field.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number uniform in `[lo, hi)` (from the next 53 random bits).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// `count` points uniform in `[lo, hi)^N`, coordinate by coordinate (the benchmarks'
    /// query points are `SplitMix64(2019).points(100_000, -1.2, 1.2)` in 2D).
    pub fn points<const N: usize>(&mut self, count: usize, lo: f64, hi: f64) -> Vec<Point<f64, N>> {
        (0..count)
            .map(|_| Point::from_fn(|_, _| self.uniform(lo, hi)))
            .collect()
    }
}

/// The regular `n`-gon of the given radius centred at the origin, vertex `k` at angle
/// `2 pi k / n` (counter-clockwise).
pub fn regular_polygon<T: Real>(n: usize, radius: T) -> Vec<Point<T, 2>> {
    star_polygon(n, radius, radius)
}

/// The star polygon with `n` vertices: vertex `k` at angle `2 pi k / n`, at radius `outer` for
/// even `k` and `inner` for odd `k` (the benchmark's star uses 1 and 0.5).
pub fn star_polygon<T: Real>(n: usize, outer: T, inner: T) -> Vec<Point<T, 2>> {
    (0..n)
        .map(|k| {
            let t = T::two_pi() * cast::<T>(k as f64) / cast::<T>(n as f64);
            let r = if k % 2 == 0 { outer } else { inner };
            Point::<T, 2>::new(r * t.cos(), r * t.sin())
        })
        .collect()
}

/// The icosphere: the icosahedron inscribed in the unit sphere, each triangle split in four
/// `subdivisions` times, new vertices pushed to the sphere (12, 42, 162, 642, ... vertices).
/// Triangles are oriented counter-clockwise seen from outside.
pub fn icosphere<T: Real>(subdivisions: usize) -> (Vec<Point<T, 3>>, Vec<[usize; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<Point<T, 3>> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Point::<T, 3>::new(cast(p[0]), cast(p[1]), cast(p[2])).normalize())
    .collect();
    let mut f: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let half = cast::<T>(0.5);
    for _ in 0..subdivisions {
        let mut mid: HashMap<(usize, usize), usize> = HashMap::new();
        let mut g = Vec::with_capacity(4 * f.len());
        for [a, b, c] in f {
            let mut m = |p: usize, q: usize| -> usize {
                *mid.entry((p.min(q), p.max(q))).or_insert_with(|| {
                    v.push(((v[p] + v[q]) * half).normalize());
                    v.len() - 1
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            g.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = g;
    }
    (v, f)
}

/// The boundary of the `N`-dimensional cross-polytope: vertices `+e_i` (index `2i`) and `-e_i`
/// (index `2i + 1`), and its `2^N` facets, one per choice of signs.
pub fn cross_polytope<T: Real, const N: usize>() -> (Vec<Point<T, N>>, Vec<[usize; N]>) {
    let mut v = Vec::with_capacity(2 * N);
    for i in 0..N {
        for s in [T::one(), -T::one()] {
            let mut p = Point::<T, N>::zeros();
            p[i] = s;
            v.push(p);
        }
    }
    let f = (0..(1usize << N))
        .map(|mask| std::array::from_fn(|i| 2 * i + ((mask >> i) & 1)))
        .collect();
    (v, f)
}

/// The boundary of the standard `N`-simplex: vertices `0, e_1, ..., e_N` and its `N + 1` facets
/// (facet `k` omits vertex `k`).
pub fn simplex_boundary<T: Real, const N: usize>() -> (Vec<Point<T, N>>, Vec<[usize; N]>) {
    let mut v = vec![Point::<T, N>::zeros()];
    for i in 0..N {
        let mut p = Point::<T, N>::zeros();
        p[i] = T::one();
        v.push(p);
    }
    let f = (0..=N)
        .map(|skip| std::array::from_fn(|k| if k < skip { k } else { k + 1 }))
        .collect();
    (v, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_mix_is_the_published_sequence() {
        // The first outputs of SplitMix64 seeded with 0 (Vigna's reference implementation).
        let mut g = SplitMix64(0);
        assert_eq!(g.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(g.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn sizes() {
        assert_eq!(icosphere::<f64>(1).0.len(), 42);
        assert_eq!(icosphere::<f64>(3).0.len(), 642);
        assert_eq!(icosphere::<f64>(2).1.len(), 320);
        assert_eq!(cross_polytope::<f64, 4>().1.len(), 16);
        assert_eq!(
            simplex_boundary::<f64, 3>().1,
            vec![[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]]
        );
        let s = star_polygon(8, 1.0f64, 0.5);
        assert!((s[1].norm() - 0.5).abs() < 1e-15 && (s[2].norm() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn icosphere_is_outward() {
        let (v, f) = icosphere::<f64>(1);
        for t in f {
            let n = (v[t[1]] - v[t[0]]).cross(&(v[t[2]] - v[t[0]]));
            assert!(n.dot(&v[t[0]]) > 0.0);
        }
    }
}
