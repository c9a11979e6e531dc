//! An independent reference: double-double arithmetic (about 32 digits) and the paper's
//! formulas written literally (Gram determinants, `d = sum |Vol| - |Vol(f)|`), evaluated at the
//! exact floating-point inputs.
#![allow(dead_code)]

use gbc::{ControlShape, Point};
use std::ops::{Add, Div, Mul, Neg, Sub};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DD {
    pub hi: f64,
    pub lo: f64,
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

impl DD {
    pub const ZERO: DD = DD { hi: 0.0, lo: 0.0 };
    pub const ONE: DD = DD { hi: 1.0, lo: 0.0 };
    pub fn new(x: f64) -> DD {
        DD { hi: x, lo: 0.0 }
    }
    pub fn abs(self) -> DD {
        if self.hi < 0.0 {
            -self
        } else {
            self
        }
    }
    pub fn sqrt(self) -> DD {
        if self.hi <= 0.0 {
            return DD::ZERO;
        }
        let s = DD::new(self.hi.sqrt());
        s + (self - s * s) / (s * DD::new(2.0))
    }
    pub fn powi(self, k: i32) -> DD {
        let mut r = DD::ONE;
        for _ in 0..k.abs() {
            r = r * self;
        }
        if k < 0 {
            DD::ONE / r
        } else {
            r
        }
    }
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
    pub fn lt(self, o: DD) -> bool {
        self.hi < o.hi || (self.hi == o.hi && self.lo < o.lo)
    }
}
impl Add for DD {
    type Output = DD;
    fn add(self, y: DD) -> DD {
        let (s, e) = two_sum(self.hi, y.hi);
        let (t, f) = two_sum(self.lo, y.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        DD { hi, lo }
    }
}
impl Neg for DD {
    type Output = DD;
    fn neg(self) -> DD {
        DD {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}
impl Sub for DD {
    type Output = DD;
    fn sub(self, y: DD) -> DD {
        self + (-y)
    }
}
impl Mul for DD {
    type Output = DD;
    fn mul(self, y: DD) -> DD {
        let p = self.hi * y.hi;
        let e = self.hi.mul_add(y.hi, -p) + (self.hi * y.lo + self.lo * y.hi);
        let (hi, lo) = quick_two_sum(p, e);
        DD { hi, lo }
    }
}
impl Div for DD {
    type Output = DD;
    fn div(self, y: DD) -> DD {
        let q1 = self.hi / y.hi;
        let r = self - y * DD::new(q1);
        let q2 = r.hi / y.hi;
        let r = r - y * DD::new(q2);
        let q3 = r.hi / y.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        DD { hi, lo } + DD::new(q3)
    }
}

/// Determinant of a k x k matrix (rows), Gaussian elimination with partial pivoting.
pub fn det(mut m: Vec<Vec<DD>>) -> DD {
    let k = m.len();
    let mut d = DD::ONE;
    for c in 0..k {
        let p = (c..k)
            .max_by(|&a, &b| m[a][c].abs().hi.total_cmp(&m[b][c].abs().hi))
            .unwrap();
        if m[p][c].hi == 0.0 {
            return DD::ZERO;
        }
        if p != c {
            m.swap(p, c);
            d = -d;
        }
        d = d * m[c][c];
        for r in c + 1..k {
            let f = m[r][c] / m[c][c];
            for j in c..k {
                let t = m[c][j];
                m[r][j] = m[r][j] - f * t;
            }
        }
    }
    d
}

fn fact(k: usize) -> DD {
    DD::new((1..=k).product::<usize>() as f64)
}

type V = Vec<DD>;

fn sub(a: &V, b: &V) -> V {
    a.iter().zip(b).map(|(x, y)| *x - *y).collect()
}
fn dot(a: &V, b: &V) -> DD {
    a.iter().zip(b).fold(DD::ZERO, |s, (x, y)| s + *x * *y)
}

/// Signed N-volume of N+1 points of R^N.
pub fn signed_volume(p: &[V]) -> DD {
    let rows: Vec<V> = p[1..].iter().map(|q| sub(q, &p[0])).collect();
    det(rows) / fact(p.len() - 1)
}

/// Unsigned k-volume of k+1 points, by the Gram determinant.
pub fn unsigned_volume(p: &[V]) -> DD {
    let k = p.len() - 1;
    if k == 0 {
        return DD::ONE;
    }
    let e: Vec<V> = p[1..].iter().map(|q| sub(q, &p[0])).collect();
    let g: Vec<V> = (0..k)
        .map(|i| (0..k).map(|j| dot(&e[i], &e[j])).collect())
        .collect();
    det(g).sqrt() / fact(k)
}

pub fn lift<const N: usize>(p: &Point<f64, N>) -> V {
    p.iter().map(|c| DD::new(*c)).collect()
}

/// The coordinates at `x` from the paper's formulas in double-double. `alpha`: `None` for
/// c = 1, `Some(a)` for c = |X - ridge centroid|^a (a integer, or 1 for the square root).
pub fn reference<const N: usize>(
    shape: &ControlShape<f64, N>,
    beta: i32,
    alpha: Option<i32>,
    x: &Point<f64, N>,
) -> Vec<f64> {
    let verts: Vec<V> = shape.vertices().iter().map(lift).collect();
    let xd = lift(x);
    let d_of = |f: &[usize; N]| -> DD {
        let pts: Vec<V> = f.iter().map(|&i| verts[i].clone()).collect();
        let mut s = -unsigned_volume(&pts);
        for i in 0..N {
            let mut q = pts.clone();
            q[i] = xd.clone();
            s = s + unsigned_volume(&q);
        }
        s
    };
    let mut w = vec![DD::ZERO; verts.len()];
    for p in shape.pairs() {
        let s_idx: Vec<usize> = p.simplex().collect();
        let s: Vec<V> = s_idx.iter().map(|&i| verts[i].clone()).collect();
        let vol = signed_volume(&s);
        let ridge: Vec<V> = s[1..N].to_vec();
        let f1: Vec<V> = s[..N].to_vec();
        let f2: Vec<V> = s[1..].to_vec();
        let sine = vol * unsigned_volume(&ridge) / (unsigned_volume(&f1) * unsigned_volume(&f2));
        if sine.abs().to_f64() <= 4.0 * N as f64 * f64::EPSILON {
            continue;
        }
        let fa = &shape.facets()[p.facets[0]];
        let fb = &shape.facets()[p.facets[1]];
        let dd = d_of(fa) * d_of(fb);
        let mut c = DD::ONE;
        if let Some(a) = alpha {
            let mut centre = vec![DD::ZERO; N];
            for r in &ridge {
                for k in 0..N {
                    centre[k] = centre[k] + r[k] / DD::new((N - 1) as f64);
                }
            }
            let dist = sub(&xd, &centre);
            let n2 = dot(&dist, &dist);
            c = if a % 2 == 0 {
                n2.powi(a / 2)
            } else {
                n2.sqrt().powi(a)
            };
        }
        let omega = DD::new(p.multiplicity as f64) * c * sine / dd.powi(beta);
        for (j, &v) in s_idx.iter().enumerate() {
            let mut q = s.clone();
            q[j] = xd.clone();
            w[v] = w[v] + omega * signed_volume(&q);
        }
    }
    let total = w.iter().fold(DD::ZERO, |a, b| a + *b);
    w.iter().map(|v| (*v / total).to_f64()).collect()
}

#[test]
fn double_double_arithmetic() {
    let third = DD::ONE / DD::new(3.0);
    let back = third * DD::new(3.0) - DD::ONE;
    assert!(back.to_f64().abs() < 1e-31);
    let r2 = DD::new(2.0).sqrt();
    assert!((r2 * r2 - DD::new(2.0)).to_f64().abs() < 1e-31);
}
