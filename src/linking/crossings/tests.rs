//! Tests of the crossing sums: linked and unlinked rings, degenerate contacts, many curves
//! against pairwise counts, strips and split segments.

use super::*;
use std::f64::consts::TAU;

fn circle(c: V3, e1: V3, e2: V3, r: f64, n: usize) -> Vec<V3> {
    (0..n)
        .map(|k| {
            let a = TAU * k as f64 / n as f64;
            [
                c[0] + r * (a.cos() * e1[0] + a.sin() * e2[0]),
                c[1] + r * (a.cos() * e1[1] + a.sin() * e2[1]),
                c[2] + r * (a.cos() * e1[2] + a.sin() * e2[2]),
            ]
        })
        .collect()
}

const DIR: V3 = [0.3, 0.5, 0.8];

fn sums(minus: &[Vec<V3>], plus: &[Vec<V3>], dir: V3) -> Sums {
    crossing_sums(
        &minus.to_vec(),
        &plus.to_vec(),
        dir,
        STRIP_RECORDS,
        &Store::in_memory(),
    )
    .unwrap()
}

#[test]
fn hopf_links_and_unlinks() {
    // a: counterclockwise about +z; b threads it downward at the origin: Lk = -1 (the
    // convention of Gauss's integral).
    let a = circle([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1.0, 64);
    let b = circle([1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0, 64);
    let far = circle([5.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0, 40);
    let rev: Vec<V3> = b.iter().rev().copied().collect();
    let s = sums(
        &[a.clone(), b.clone()],
        &[b.clone(), a.clone(), far, rev],
        DIR,
    );
    // A curve and its own copy (or reverse) meet everywhere: those pairs, and only
    // those, are ambiguous.
    let same = [1, 4, 7];
    for k in 0..8 {
        assert_eq!(s.ambiguous[k], same.contains(&k), "pair {k}");
        if !same.contains(&k) {
            assert_eq!(s.over[k], s.under[k], "pair {k}");
            assert_eq!(s.over[k], [-1, 0, 0, 1, 0, -1, 0, 0][k], "pair {k}");
        }
    }
    assert!(s.stats.crossings > 0);
    for dir in [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.1, -0.7, 0.2]] {
        let t = sums(std::slice::from_ref(&a), std::slice::from_ref(&b), dir);
        assert_eq!((t.over[0], t.under[0]), (-1, -1), "{dir:?}");
    }
}

#[test]
fn degenerate_contacts_are_counted_consistently() {
    // Axis-aligned squares with vertices on each other's edges, projected straight down:
    // every contact is degenerate, and only the perturbation decides.
    let sq = |x0: f64, y0: f64, z: f64, w: f64| {
        vec![
            [x0, y0, z],
            [x0 + w, y0, z],
            [x0 + w, y0 + w, z],
            [x0, y0 + w, z],
        ]
    };
    let minus = vec![
        sq(0.0, 0.0, 0.0, 2.0),
        sq(1.0, 0.0, 1.0, 2.0),
        sq(0.0, 0.0, 0.0, 1.0),
    ];
    let plus = vec![
        sq(1.0, 1.0, 1.0, 2.0),
        sq(0.0, 0.0, 2.0, 2.0),
        sq(2.0, 0.0, -1.0, 1.0),
        sq(0.5, -1.0, 0.5, 3.0),
    ];
    let s = sums(&minus, &plus, [0.0, 0.0, 1.0]);
    for k in 0..s.over.len() {
        // Overlapping collinear edges are reported, everything else is consistent.
        if !s.ambiguous[k] {
            assert_eq!(s.over[k], s.under[k], "pair {k}");
            assert_eq!(s.over[k], 0, "coplanar-level squares do not link");
        }
    }
    // A square and a vertical square through it: one threads the other.
    let vert = vec![
        [1.0, 1.0, -1.0],
        [1.0, 1.0, 1.0],
        [3.0, 1.0, 1.0],
        [3.0, 1.0, -1.0],
    ];
    let t = sums(&[sq(0.0, 0.0, 0.0, 2.0)], &[vert], [0.0, 1.0, 0.0]);
    assert_eq!(t.over[0], t.under[0]);
    assert_eq!(t.over[0].abs(), 1);
}

#[test]
fn many_curves_agree_with_pairwise_counts() {
    // Random small loops: the grid result for all pairs at once equals the result of
    // each pair alone (a one-pair grid), whatever the chunking.
    let mut seed = 7u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut curves = Vec::new();
    for _ in 0..12 {
        let c = [rnd(), rnd(), rnd()];
        let n = 5 + (rnd().abs() * 20.0) as usize;
        let curve: Vec<V3> = (0..n)
            .map(|_| [c[0] + rnd(), c[1] + rnd(), c[2] + rnd()])
            .collect();
        curves.push(curve);
    }
    let (minus, plus) = curves.split_at(6);
    let s = sums(minus, plus, DIR);
    assert_eq!(s.over, s.under);
    for i in 0..6 {
        for j in 0..6 {
            let one = sums(&minus[i..=i], &plus[j..=j], DIR);
            assert_eq!(one.over[0], s.over[i * 6 + j], "pair {i} {j}");
        }
    }
    assert!(s.over.iter().any(|&x| x != 0), "some random loops link");
}

#[test]
fn strips_add_up_to_the_whole_grid() {
    // Rings threading a long chain of rings: cut into many strips of few records, the
    // sums are those of each pair on its own grid.
    let rings = |x0: f64, n: usize, vertical: bool| -> Vec<Vec<V3>> {
        (0..n)
            .map(|k| {
                let c = [x0 + 1.5 * k as f64, 0.0, 0.0];
                if vertical {
                    circle(c, [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0, 24)
                } else {
                    circle(c, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1.0, 24)
                }
            })
            .collect()
    };
    let (minus, plus) = (rings(0.0, 8, false), rings(0.75, 8, true));
    let s = crossing_sums(&minus, &plus, DIR, 16, &Store::in_memory()).unwrap();
    assert!(s.stats.strips > 4, "{:?}", s.stats);
    assert_eq!(s.over, s.under);
    let mut linked = 0;
    for i in 0..8 {
        for j in 0..8 {
            let one = crossing_sums(
                &minus[i..=i].to_vec(),
                &plus[j..=j].to_vec(),
                DIR,
                u64::MAX,
                &Store::in_memory(),
            )
            .unwrap();
            assert_eq!(one.stats.strips, 1);
            assert_eq!(one.over[0], s.over[i * 8 + j], "pair {i} {j}");
            linked += (one.over[0] != 0) as usize;
        }
    }
    // Each vertical ring threads the two flat rings around it.
    assert_eq!(linked, 15);
}

#[test]
fn long_segments_are_split_into_cell_sized_pieces() {
    // A diamond of four long diagonal segments (a bounding-box grid would list each in
    // about 10^5 cells), threaded by forty small rings of 32 short segments each.
    let diamond = vec![
        [50.0, 0.0, 0.0],
        [100.0, 50.0, 0.0],
        [50.0, 100.0, 0.0],
        [0.0, 50.0, 0.0],
    ];
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let rings: Vec<Vec<V3>> = (0..40)
        .map(|k| {
            let t = 1.0 + 1.2 * k as f64;
            circle([50.0 + t, t, 0.0], [h, -h, 0.0], [0.0, 0.0, 1.0], 0.5, 32)
        })
        .collect();
    let s = sums(std::slice::from_ref(&diamond), &rings, DIR);
    assert_eq!(s.over, s.under);
    assert!(s.over.iter().all(|&x| x == -1), "{:?}", s.over);
    let segments = 4 + 40 * 32;
    assert!(s.stats.segments <= segments as u64 * 5 / 4, "{:?}", s.stats);
    assert!(s.stats.entries <= 8 * s.stats.segments, "{:?}", s.stats);
}

#[test]
fn empty_and_degenerate_curves() {
    let a = circle([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1.0, 16);
    let point = vec![[0.0, 0.0, 0.5]; 3];
    let s = sums(&[vec![], point, a.clone()], &[a.clone(), vec![]], DIR);
    assert_eq!(s.over, vec![0; 6]);
    let s = sums(&[], &[a], DIR);
    assert!(s.over.is_empty());
}
