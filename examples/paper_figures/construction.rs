//! The paper's construction figures, drawn from the crate's own objects: Figure 1 (the triangle
//! areas of a corner), Figure 3 (two facets on a ridge span a simplex), Figure 4 (the closed
//! walk around a tree), Figure 6 (a graph with two components), and the angular order of
//! k >= 4 facets around a non-manifold ridge with the pairs the crate takes.

use crate::font::{self, Align};
use crate::plot::{caption, hatched, row, titled, INK, PALETTE};
use crate::raster::{mix, Image, Rgb, BLACK, WHITE};
use crate::scenes::{
    basis, basis_scale, draw_edges, field, p2, render, save, with_bar, Camera, Mesh, Res, View, P2,
    P3,
};
use crate::Config;
use gbc::simplex::{kappa_free_sine, signed_volume};
use gbc::{ControlShape, Point, YanSchaefer};
use std::f64::consts::PI;

const LIGHT: Rgb = Rgb(190, 190, 190);

/// A label with a white halo next to a point of the view, `dir` pixels away.
fn tag(img: &mut Image, at: (f64, f64), dir: (f64, f64), text: &str, size: f64, c: Rgb) {
    font::label_halo(
        img,
        at.0 + dir.0,
        at.1 + dir.1,
        text,
        size,
        Align::Centre,
        c,
        WHITE,
    );
}

fn unit(p: P2) -> P2 {
    p / p.norm()
}

/// Signed area of the triangle (a, b, c), by the crate.
fn area(a: P2, b: P2, c: P2) -> f64 {
    signed_volume(&a, &[b, c])
}

/// Fills a triangle with `c` at 30% or, if its signed area is negative, hatches it in `c`.
fn shade_triangle(img: &mut Image, view: View, t: [P2; 3], c: Rgb, size: f64) {
    let px: Vec<(f64, f64)> = t.iter().map(|p| view.pixel(p)).collect();
    if area(t[0], t[1], t[2]) >= 0.0 {
        img.fill_polygon(&px, c, 0.3);
    } else {
        let mut mask = Image::new(img.w, img.h, BLACK);
        mask.fill_polygon(&px, WHITE, 1.0);
        for j in 0..img.h {
            for i in 0..img.w {
                if mask.get(i, j) == WHITE && hatched(i, j, size * 1.5) {
                    img.px[j * img.w + i] = mix(img.get(i, j), c, 0.8);
                }
            }
        }
    }
}

/// Figure 1 of the paper: the corner triangle P_{i-1} P_i P_{i+1} of a polygon and the signed
/// areas A_{i-1}, B_i, A_i that X cuts it into (Cramer's rule); on the right X lies beyond the
/// chord, where B_i is negative.
pub fn triangle_areas(cfg: &Config) -> Res {
    let ts = cfg.text();
    let poly = [
        p2(-0.95, -0.5),
        p2(0.2, -0.95),
        p2(1.1, 0.05),
        p2(0.05, 0.95),
        p2(-0.95, 0.5),
    ];
    // The corner at P_i = poly[2].
    let (pm, pi, pp) = (poly[1], poly[2], poly[3]);
    let view = View::new(0.2, 0.0, 1.35, cfg.panel);
    let mut panels = Vec::new();
    for (x, title) in [
        (p2(0.5, 0.0), "X inside the corner"),
        (p2(-0.45, 0.1), "X beyond the chord"),
    ] {
        let mut img = Image::new(cfg.panel, cfg.panel, WHITE);
        let parts = [
            ([x, pm, pi], PALETTE[0], "A_{i-1}"),
            ([pm, x, pp], PALETTE[1], "B_i"),
            ([x, pi, pp], PALETTE[2], "A_i"),
        ];
        for (t, c, _) in &parts {
            shade_triangle(&mut img, view, *t, *c, ts);
        }
        let w = (cfg.panel as f64 / 160.0).max(1.0);
        for k in 0..poly.len() {
            let (a, b) = (
                view.pixel(&poly[k]),
                view.pixel(&poly[(k + 1) % poly.len()]),
            );
            img.line(a, b, w, LIGHT);
        }
        img.line(view.pixel(&pm), view.pixel(&pi), 1.5 * w, BLACK);
        img.line(view.pixel(&pi), view.pixel(&pp), 1.5 * w, BLACK);
        img.dashed(view.pixel(&pm), view.pixel(&pp), w, 5.0 * w, INK);
        for q in [pm, pi, pp] {
            img.line(view.pixel(&x), view.pixel(&q), 0.7 * w, INK);
        }
        for (t, c, name) in &parts {
            let centre = (t[0] + t[1] + t[2]) / 3.0;
            tag(
                &mut img,
                view.pixel(&centre),
                (0.0, 0.0),
                name,
                ts,
                mix(*c, BLACK, 0.4),
            );
        }
        for p in poly {
            img.disc(view.pixel(&p), 2.0 * w, BLACK);
        }
        img.disc(view.pixel(&x), 2.5 * w, PALETTE[3]);
        let s = 11.0 * ts;
        tag(&mut img, view.pixel(&pm), (0.0, s), "P_{i-1}", ts, INK);
        tag(&mut img, view.pixel(&pi), (s * 1.2, 0.0), "P_i", ts, INK);
        tag(&mut img, view.pixel(&pp), (0.0, -s), "P_{i+1}", ts, INK);
        tag(
            &mut img,
            view.pixel(&x),
            (-s * 0.8, -s * 0.6),
            "X",
            ts,
            PALETTE[3],
        );
        let c = area(pm, pi, pp);
        let v: Vec<f64> = parts
            .iter()
            .map(|(t, _, _)| area(t[0], t[1], t[2]))
            .collect();
        let cap = caption(
            img.w,
            &[
                format!("A_{{i-1}} = {:.3}, B_i = {:.3},", v[0], v[1]),
                format!("A_i = {:.3}; sum = C_i = {c:.3}", v[2]),
            ],
            ts * 0.85,
        );
        panels.push(crate::plot::stack(&[titled(&img, title, ts), cap]));
    }
    save(
        cfg,
        "construction_triangle_areas.png",
        &row(&panels),
        "Figure 1: the corner triangle and the signed areas A_{i-1}, B_i, A_i (B_i < 0 on the right)",
    )
}

/// Figure 3 of the paper: two triangles f1 = (a, r1, r2), f2 = (b, r1, r2) on a common edge
/// span the tetrahedron S = (a, r1, r2, b); on the right the same seen along the ridge, with
/// the dihedral angle phi whose sine the crate computes by the law of sines.
pub fn pair_simplex(cfg: &Config) -> Res {
    let ts = cfg.text();
    let r1 = P3::from([0.75, 0.0, 0.0]);
    let r2 = P3::from([-0.75, 0.0, 0.0]);
    let a = P3::from([-0.25, 0.2, 0.95]);
    let b = P3::from([0.35, 0.5, -0.85]);
    let pts = [a, r1, r2, b];
    let tris = [[0usize, 1, 2], [3, 1, 2]];
    let mesh = Mesh {
        pts: &pts,
        tris: &tris,
        colours: vec![mix(PALETTE[0], WHITE, 0.3), mix(PALETTE[1], WHITE, 0.3)],
    };
    let w = (cfg.panel as f64 / 160.0).max(1.0);
    let edges = |c: Rgb| {
        vec![
            (r1, r2, BLACK, 2.5 * w),
            (a, r1, c, w),
            (a, r2, c, w),
            (b, r1, c, w),
            (b, r2, c, w),
        ]
    };
    let cam = Camera {
        yaw: -0.5,
        pitch: 0.5,
        half: 1.25,
        px: cfg.panel,
    };
    let mut left = render(&cam, &mesh, None, &edges(INK));
    // The simplex's sixth edge (a, b), which no facet has.
    let (pa, pb) = (cam.project(&a), cam.project(&b));
    left.dashed((pa[0], pa[1]), (pb[0], pb[1]), w, 5.0 * w, PALETTE[3]);
    let s = 12.0 * ts;
    let at = |p: &P3| {
        let q = cam.project(p);
        (q[0], q[1])
    };
    tag(&mut left, at(&a), (0.0, -s), "a = P^1", ts, INK);
    tag(
        &mut left,
        at(&r1),
        (s * 1.5, -s * 0.5),
        "r_1 = P^2",
        ts,
        INK,
    );
    tag(
        &mut left,
        at(&r2),
        (-s * 1.5, s * 0.5),
        "r_2 = P^3",
        ts,
        INK,
    );
    tag(&mut left, at(&b), (0.0, s), "b = P^4", ts, INK);
    let mid = |p: &P3, q: &P3, o: &P3| at(&((p + q + o) / 3.0));
    tag(&mut left, mid(&a, &r1, &r2), (0.0, 0.0), "f_1", ts, INK);
    tag(&mut left, mid(&b, &r1, &r2), (0.0, 0.0), "f_2", ts, INK);

    // Along the ridge: the camera looks down the x axis.
    let along = Camera {
        yaw: PI / 2.0,
        pitch: 0.0,
        half: 1.25,
        px: cfg.panel,
    };
    let mut right = Image::new(cfg.panel, cfg.panel, WHITE);
    let o = along.project(&r2);
    let (qa, qb) = (along.project(&a), along.project(&b));
    right.line((o[0], o[1]), (qa[0], qa[1]), 2.0 * w, PALETTE[0]);
    right.line((o[0], o[1]), (qb[0], qb[1]), 2.0 * w, PALETTE[1]);
    let ang = |q: [f64; 3]| (o[1] - q[1]).atan2(q[0] - o[0]);
    let (ta, tb) = (ang(qa), ang(qb));
    let (t0, t1) = if tb > ta { (ta, tb) } else { (tb, ta) };
    let (t0, t1) = if t1 - t0 > PI {
        (t1, t0 + 2.0 * PI)
    } else {
        (t0, t1)
    };
    let r = cfg.panel as f64 * 0.16;
    right.arc((o[0], o[1]), r, t0, t1, w, PALETTE[3]);
    right.disc((o[0], o[1]), 3.0 * w, BLACK);
    let measured = (t1 - t0).to_degrees();
    let sine = 1.5 * kappa_free_sine(&a, &[r1, r2], &b).ok_or("flat pair")?;
    let tm = (t0 + t1) / 2.0;
    tag(
        &mut right,
        (o[0] + 1.45 * r * tm.cos(), o[1] - 1.45 * r * tm.sin()),
        (0.0, 0.0),
        "φ",
        ts * 1.2,
        PALETTE[3],
    );
    tag(&mut right, (qa[0], qa[1]), (0.0, -s), "f_1", ts, INK);
    tag(&mut right, (qb[0], qb[1]), (0.0, s), "f_2", ts, INK);
    tag(&mut right, (o[0], o[1]), (-s * 2.6, 0.0), "ridge", ts, INK);
    let vol = signed_volume(&a, &[r1, r2, b]);
    let cap = caption(
        cfg.panel,
        &[
            format!(
                "φ = {measured:.1}°: sin φ = {:.4}",
                measured.to_radians().sin()
            ),
            format!("law of sines (crate): {sine:.4}"),
        ],
        ts * 0.85,
    );
    let right = crate::plot::stack(&[titled(&right, "seen along the ridge", ts), cap]);
    let lcap = caption(
        cfg.panel,
        &[
            "dashed: the edge (a, b) of S_p".to_string(),
            format!("Vol(S_p) = {vol:.4}"),
        ],
        ts * 0.85,
    );
    let left = crate::plot::stack(&[titled(&left, "f_1 and f_2 span S_p", ts), lcap]);
    let fig = row(&[left, right]);
    save(
        cfg,
        "construction_pair_simplex.png",
        &fig,
        "Figure 3: two triangles sharing an edge span a tetrahedron; the dihedral angle along the ridge",
    )
}

/// The tree of Figure 4 of the paper, P1..P7 (indices 0..6), and its edges.
fn figure4_tree() -> (Vec<P2>, Vec<[usize; 2]>) {
    let v = vec![
        p2(-1.0, 0.0),   // P1
        p2(-0.35, 0.0),  // P2
        p2(0.35, -0.2),  // P3
        p2(0.9, 0.2),    // P4
        p2(1.45, -0.35), // P5
        p2(1.0, 0.85),   // P6
        p2(-0.35, 0.8),  // P7
    ];
    let e = vec![[0, 1], [1, 6], [1, 2], [2, 3], [3, 5], [3, 4]];
    (v, e)
}

/// The closed walk around a tree drawn in the plane: from each vertex, leave by the next edge
/// clockwise from the one the walk arrived by.
fn walk_around(v: &[P2], e: &[[usize; 2]], start: [usize; 2]) -> Vec<usize> {
    let angle = |from: usize, to: usize| {
        let d = v[to] - v[from];
        d[1].atan2(d[0])
    };
    let mut walk = vec![start[0]];
    let (mut prev, mut cur) = (start[0], start[1]);
    for _ in 0..4 * e.len() {
        walk.push(cur);
        let back = angle(cur, prev);
        // The smallest clockwise turn from the way back (which is taken only at a leaf).
        let turn = |n: usize| {
            let t = (back - angle(cur, n)).rem_euclid(2.0 * PI);
            if n == prev || t == 0.0 {
                2.0 * PI
            } else {
                t
            }
        };
        let next = e
            .iter()
            .filter_map(|x| match (x[0] == cur, x[1] == cur) {
                (true, _) => Some(x[1]),
                (_, true) => Some(x[0]),
                _ => None,
            })
            .min_by(|&p, &q| turn(p).total_cmp(&turn(q)))
            .unwrap_or(prev);
        prev = cur;
        cur = next;
        if prev == start[0] && cur == start[1] {
            walk.pop();
            break;
        }
    }
    walk
}

/// Figure 4 of the paper: a tree (left) and the closed walk around it (right), the degenerate
/// polygon P1, P2, P7, P2, P3, P4, P6, P4, P5, P4, P3, P2, with its order.
pub fn closed_walk(cfg: &Config) -> Res {
    let ts = cfg.text();
    let (v, e) = figure4_tree();
    let walk = walk_around(&v, &e, [0, 1]);
    let paper = [0usize, 1, 6, 1, 2, 3, 5, 3, 4, 3, 2, 1];
    if walk != paper {
        return Err(format!("walk {walk:?} is not the paper's {paper:?}").into());
    }
    let shape = ControlShape::closed_walk(v.clone(), &walk)?;
    let flat: Vec<usize> = (0..walk.len())
        .filter(|&i| walk[(i + walk.len() - 1) % walk.len()] == walk[(i + 1) % walk.len()])
        .collect();
    let view = View::new(0.2, 0.2, 1.45, cfg.panel);
    let w = (cfg.panel as f64 / 160.0).max(1.0);
    let s = 11.0 * ts;
    let names: Vec<String> = (1..=v.len()).map(|k| format!("P_{k}")).collect();
    let label_dir = [
        (0.0, -s),
        (-s * 0.6, s),
        (0.0, s),
        (s * 0.9, -s * 0.5),
        (0.0, s),
        (s, 0.0),
        (-s, 0.0),
    ];
    let mut left = Image::new(cfg.panel, cfg.panel, WHITE);
    draw_edges(&mut left, view, &v, &e, None);
    for (k, p) in v.iter().enumerate() {
        tag(&mut left, view.pixel(p), label_dir[k], &names[k], ts, INK);
    }
    let mut right = Image::new(cfg.panel, cfg.panel, WHITE);
    for x in &e {
        right.line(view.pixel(&v[x[0]]), view.pixel(&v[x[1]]), w, LIGHT);
    }
    // The walk offset to its left-hand side (it turns left at every branching vertex), so
    // that it runs around the tree.
    let delta = 0.09;
    let n = walk.len();
    let mut path: Vec<(P2, usize)> = Vec::new();
    for k in 0..n {
        let (u, c, x) = (v[walk[(k + n - 1) % n]], v[walk[k]], v[walk[(k + 1) % n]]);
        let (d1, d2) = (unit(c - u), unit(x - c));
        let (n1, n2) = (p2(-d1[1], d1[0]), p2(-d2[1], d2[0]));
        if (u - x).norm() < 1e-12 {
            // Turning back at a leaf: round the end.
            for t in 0..=6 {
                let a = PI * t as f64 / 6.0;
                path.push((c + (n1 * a.cos() + d1 * a.sin()) * delta, k));
            }
        } else {
            let m = (n1 + n2) / (1.0 + n1.dot(&n2)).max(0.2);
            path.push((c + m * delta, k));
        }
    }
    let px: Vec<(f64, f64)> = path.iter().map(|(p, _)| view.pixel(p)).collect();
    for i in 0..px.len() {
        let (a, b) = (px[i], px[(i + 1) % px.len()]);
        if path[i].1 != path[(i + 1) % px.len()].1 {
            // The middle of a walk step: an arrow.
            let m = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
            right.line(a, m, 1.3 * w, PALETTE[0]);
            right.arrow(a, m, 1.3 * w, 6.0 * w, PALETTE[0]);
            right.line(m, b, 1.3 * w, PALETTE[0]);
        } else {
            right.line(a, b, 1.3 * w, PALETTE[0]);
        }
    }
    for (k, &i) in walk.iter().enumerate() {
        // The k-th corner of the walk, numbered next to its offset position.
        let pos: Vec<P2> = path
            .iter()
            .filter(|(_, j)| *j == k)
            .map(|(p, _)| *p)
            .collect();
        let mid = pos[pos.len() / 2];
        let out = v[i] + unit(mid - v[i]) * (delta * 2.3);
        let c = if flat.contains(&k) { PALETTE[3] } else { INK };
        tag(
            &mut right,
            view.pixel(&out),
            (0.0, 0.0),
            &format!("{}", k + 1),
            ts * 0.85,
            c,
        );
    }
    for p in &v {
        right.disc(view.pixel(p), 1.8 * w, BLACK);
    }
    let seq: Vec<String> = walk.iter().map(|&i| format!("P_{}", i + 1)).collect();
    let cap = caption(
        2 * cfg.panel + 18,
        &[
            format!("walk: {}", seq.join(" ")),
            format!(
                "{} corners; the {} at the leaves are flat (red numbers)",
                shape.pairs().len(),
                flat.len()
            ),
        ],
        ts * 0.85,
    );
    let fig = crate::plot::stack(&[
        row(&[
            titled(&left, "a tree", ts),
            titled(&right, "the closed walk around it", ts),
        ]),
        cap,
    ]);
    save(
        cfg,
        "construction_closed_walk.png",
        &fig,
        "Figure 4: a tree and the closed walk around it (the paper's order, computed from the drawing)",
    )
}

/// The direction angle of `to` seen from `from` (radians, counter-clockwise).
fn dir(from: P2, to: P2) -> f64 {
    let d = to - from;
    d[1].atan2(d[0])
}

/// The arc of an angular gap at `centre` from the direction of `ends.0` counter-clockwise to
/// the direction of `ends.1`, of radius `r` pixels and width `w`.
fn gap_arc(img: &mut Image, view: View, centre: P2, ends: (P2, P2), r: f64, w: f64, c: Rgb) {
    let t0 = dir(centre, ends.0);
    let mut t1 = dir(centre, ends.1);
    while t1 <= t0 {
        t1 += 2.0 * PI;
    }
    let m = 0.12;
    img.arc(view.pixel(&centre), r, t0 + m, t1 - m, w, c);
}

/// Figure 6 of the paper: a control shape with two components, one with a cycle and a
/// branching vertex P4; every pair the crate forms drawn as an arc in its angular gap (a
/// degree-2 vertex has its pair on both sides), and one basis function.
pub fn two_components(cfg: &Config) -> Res {
    let ts = cfg.text();
    let v = vec![
        p2(-1.25, 0.55), // P1
        p2(-1.2, -0.45), // P2
        p2(-0.5, 0.05),  // P3
        p2(0.2, 0.05),   // P4
        p2(0.5, -0.65),  // P5
        p2(0.95, 0.1),   // P6
        p2(0.35, 0.75),  // P7
        p2(1.35, 0.95),  // P8
        p2(1.65, 0.3),   // P9
        p2(1.3, -0.3),   // P10
        p2(1.7, -0.85),  // P11
    ];
    let e = vec![
        [0, 1],
        [1, 2],
        [2, 0],
        [2, 3],
        [3, 4],
        [3, 5],
        [3, 6],
        [7, 8],
        [8, 9],
        [9, 10],
    ];
    let shape = ControlShape::new(v.clone(), e.clone())?;
    let view = View::new(0.22, 0.05, 1.75, cfg.panel);
    let w = (cfg.panel as f64 / 160.0).max(1.0);
    let mut left = Image::new(cfg.panel, cfg.panel, WHITE);
    draw_edges(&mut left, view, &v, &e, Some(3));
    let r = cfg.panel as f64 * 0.04;
    let mut at_p4 = Vec::new();
    for (k, p) in shape.pairs().iter().enumerate() {
        let c = PALETTE[k % PALETTE.len()];
        let centre = v[p.ridge()[0]];
        let (a, b) = (v[p.first_apex], v[p.second_apex()]);
        gap_arc(&mut left, view, centre, (a, b), r, 1.6 * w, c);
        if p.multiplicity == 2 {
            gap_arc(&mut left, view, centre, (b, a), r, 1.6 * w, c);
        }
        if p.ridge()[0] == 3 {
            at_p4.push(format!(
                "(P_{}, P_4, P_{})",
                p.first_apex + 1,
                p.second_apex() + 1
            ));
        }
    }
    let s = 10.0 * ts;
    for (k, p) in v.iter().enumerate() {
        let dirs = [
            (0.0, -s),
            (-s, 0.0),
            (-s * 0.4, -s),
            (-s * 0.2, s * 1.1),
            (0.0, s),
            (s * 1.1, 0.0),
            (0.0, -s),
            (s * 0.4, -s),
            (s * 0.4, s),
            (-s * 1.3, 0.0),
            (s * 0.2, s),
        ];
        tag(
            &mut left,
            view.pixel(p),
            dirs[k],
            &format!("P_{{{}}}", k + 1),
            ts,
            INK,
        );
    }
    let coords = YanSchaefer::standard(shape.clone())?;
    let (scale, ticks) = basis_scale();
    let mut right = field(view, &scale, ts, &basis(&coords, 3));
    draw_edges(&mut right, view, &v, &e, Some(3));
    let panels = row(&[
        titled(&left, "the crate's pairs", ts),
        titled(&right, "λ of P_4 (c = 1, β = 1)", ts),
    ]);
    let fig = with_bar(cfg, &panels, &scale, &ticks, "λ");
    let cap = caption(
        fig.w,
        &[
            format!(
                "{} pairs, one arc each in its angular gap; at the branching vertex P_4:",
                shape.pairs().len()
            ),
            at_p4.join(", "),
            "leaves: no pair; a degree-2 vertex: its pair on both sides (two arcs)".to_string(),
        ],
        ts * 0.85,
    );
    save(
        cfg,
        "construction_two_components.png",
        &crate::plot::stack(&[fig, cap]),
        "Figure 6: two components, a cycle and a branching vertex; the pairs of the cyclic rule",
    )
}

/// k = 5 triangles around one edge (a non-manifold ridge): the angular order the crate sorts
/// them in and the k consecutive pairs it takes (not every one of the k(k-1)/2 pairs).
pub fn ridge_order(cfg: &Config) -> Res {
    let ts = cfg.text();
    // The ridge on the z axis; apexes at irregular angles, listed out of angular order.
    let angles = [2.3f64, 0.35, 5.0, 1.35, 3.75];
    let mut pts = vec![P3::from([0.0, 0.0, -0.7]), P3::from([0.0, 0.0, 0.7])];
    for (j, t) in angles.iter().enumerate() {
        let r = 0.8 + 0.12 * j as f64;
        pts.push(P3::from([
            r * t.cos(),
            r * t.sin(),
            0.25 * (j as f64 - 2.0) * 0.4,
        ]));
    }
    let facets: Vec<[usize; 3]> = (0..angles.len()).map(|j| [0, 1, 2 + j]).collect();
    let shape = ControlShape::new(
        pts.iter().map(|p| Point::from([p[0], p[1], p[2]])),
        facets.clone(),
    )?;
    let pairs: Vec<[usize; 2]> = shape
        .pairs()
        .iter()
        .filter(|p| p.ridge() == [0, 1])
        .map(|p| p.facets)
        .collect();
    let cam = Camera {
        yaw: 0.5,
        pitch: 0.85,
        half: 1.45,
        px: cfg.panel,
    };
    let colours: Vec<Rgb> = (0..facets.len())
        .map(|j| mix(PALETTE[j], WHITE, 0.3))
        .collect();
    let mesh = Mesh {
        pts: &pts,
        tris: &facets,
        colours: colours.clone(),
    };
    let w = (cfg.panel as f64 / 160.0).max(1.0);
    let lines: Vec<(P3, P3, Rgb, f64)> = std::iter::once((pts[0], pts[1], BLACK, 2.5 * w))
        .chain((0..facets.len()).flat_map(|j| {
            [
                (pts[0], pts[2 + j], INK, 0.7 * w),
                (pts[1], pts[2 + j], INK, 0.7 * w),
            ]
        }))
        .collect();
    let mut left = render(&cam, &mesh, None, &lines);
    let s = 10.0 * ts;
    for j in 0..facets.len() {
        let q = cam.project(&pts[2 + j]);
        tag(
            &mut left,
            (q[0], q[1]),
            (0.0, -s),
            &format!("f_{j}"),
            ts,
            INK,
        );
    }
    // Along the ridge: the facets are rays, the pairs arcs between neighbours.
    let view = View::new(0.0, 0.0, 1.6, cfg.panel);
    let mut right = Image::new(cfg.panel, cfg.panel, WHITE);
    let o = p2(0.0, 0.0);
    let apex = |j: usize| p2(pts[2 + j][0], pts[2 + j][1]);
    for (j, &c) in PALETTE.iter().enumerate().take(facets.len()) {
        right.line(view.pixel(&o), view.pixel(&apex(j)), 2.0 * w, c);
        let t = dir(o, apex(j));
        let lab = o + p2(t.cos(), t.sin()) * (apex(j).norm() + 0.17);
        tag(
            &mut right,
            view.pixel(&lab),
            (0.0, 0.0),
            &format!("f_{j}"),
            ts,
            INK,
        );
    }
    let base = cfg.panel as f64 * 0.12;
    let mut listed = Vec::new();
    for (k, pr) in pairs.iter().enumerate() {
        // The arc between the two facets that contains no other facet.
        let (ta, tb) = (dir(o, apex(pr[0])), dir(o, apex(pr[1])));
        let ccw = |from: f64, to: f64| (to - from).rem_euclid(2.0 * PI);
        let free = |from: f64, to: f64| {
            (0..facets.len()).all(|j| {
                let t = dir(o, apex(j));
                let g = ccw(from, t);
                g < 1e-9 || g >= ccw(from, to) - 1e-9
            })
        };
        let (t0, t1) = if free(ta, tb) {
            (ta, ta + ccw(ta, tb))
        } else {
            (tb, tb + ccw(tb, ta))
        };
        let r = base * 1.6;
        let m = 0.05;
        right.arc(view.pixel(&o), r, t0 + m, t1 - m, 1.6 * w, INK);
        let tm = (t0 + t1) / 2.0;
        let c = view.pixel(&o);
        tag(
            &mut right,
            (c.0 + r * tm.cos(), c.1 - r * tm.sin()),
            (0.0, 0.0),
            &format!("{}", k + 1),
            ts * 0.8,
            INK,
        );
        listed.push(format!("{}: (f_{}, f_{})", k + 1, pr[0], pr[1]));
    }
    right.disc(view.pixel(&o), 3.0 * w, BLACK);
    let k = facets.len();
    let cap = caption(
        2 * cfg.panel + 18,
        &[
            format!("the crate's pairs around the ridge (k = {k}, each counted once):"),
            listed.join(", "),
            format!(
                "k consecutive pairs, not all k(k-1)/2 = {} unordered pairs",
                k * (k - 1) / 2
            ),
        ],
        ts * 0.85,
    );
    let fig = crate::plot::stack(&[
        row(&[
            titled(&left, "5 triangles on one edge", ts),
            titled(&right, "seen along the edge", ts),
        ]),
        cap,
    ]);
    save(
        cfg,
        "ridge_angular_order.png",
        &fig,
        "the angular order of k = 5 facets around a non-manifold ridge and the consecutive pairs",
    )
}
