//! The search's pieces against their naive twins: both kernels' pair tests against the
//! first version's (`naive`), and whole searches against every pair by the naive test, on
//! small coordinates that make coplanar, collinear and coincident configurations common.

use proptest::prelude::*;

use super::exact::{Float, Grid, Kernel};
use super::geometry::{self, Tri};
use super::*;

#[test]
fn spread_interleaves() {
    assert_eq!(spread(0b111), 0b1001001);
    assert_eq!(spread(0x1f_ffff).count_ones(), 21);
}

#[test]
fn f32_rounding_is_outward() {
    for x in [0.1f64, -0.1, 1e-50, -1e-50, 3.0, 1e39, -1e39] {
        assert!((f32_down(x) as f64) <= x, "{x}");
        assert!((f32_up(x) as f64) >= x, "{x}");
    }
}

/// The pair in both kernels and in the naive test, which must agree.
fn all_agree(va: [u32; 3], pa: [[f64; 3]; 3], vb: [u32; 3], pb: [[f64; 3]; 3]) -> Option<u8> {
    let want = naive::intersecting(&va, &pa, &vb, &pb);
    let float = geometry::intersecting::<Float>(&Tri::new(va, pa), &Tri::new(vb, pb));
    assert_eq!(float, want, "float kernel: {va:?} {pa:?} / {vb:?} {pb:?}");
    let all: Vec<f64> = pa.iter().chain(&pb).flatten().copied().collect();
    if let Some(g) = Grid::of(all.into_iter()) {
        let (ga, gb) = (pa.map(|p| g.point(p)), pb.map(|p| g.point(p)));
        let grid = geometry::intersecting::<Grid>(&Tri::new(va, ga), &Tri::new(vb, gb));
        assert_eq!(grid, want, "grid kernel: {va:?} {pa:?} / {vb:?} {pb:?}");
    }
    want
}

#[test]
fn coplanar_angles_at_a_shared_vertex() {
    let o = [0.0, 0.0, 0.0];
    let t = [o, [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
    // Opposite quadrants: the sides at o are collinear but point away.
    let opposite = [o, [-2.0, 0.0, 0.0], [0.0, -2.0, 0.0]];
    assert_eq!(all_agree([0, 1, 2], t, [0, 3, 4], opposite), None);
    // A side along a side of the other: they share a segment.
    let along = [o, [1.0, 0.0, 0.0], [1.0, -2.0, 0.0]];
    assert_eq!(all_agree([0, 1, 2], t, [0, 3, 4], along), Some(1));
    // Inside the other's angle.
    let inner = [o, [1.0, 0.5, 0.0], [0.5, 1.0, 0.0]];
    assert_eq!(all_agree([0, 1, 2], t, [0, 3, 4], inner), Some(1));
    // Around it (the other inside this one's angle).
    let outer = [o, [4.0, -1.0, 0.0], [-1.0, 4.0, 0.0]];
    assert_eq!(all_agree([0, 1, 2], t, [0, 3, 4], outer), Some(1));
    // Touching at o only, the sides at right angles.
    let beside = [o, [0.0, -2.0, 0.0], [2.0, -2.0, 0.0]];
    assert_eq!(all_agree([0, 1, 2], t, [0, 3, 4], beside), None);
}

#[test]
fn the_grid_kernel_is_the_float_one() {
    let pts = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.25, 0.5, 3.0],
        [-7.5, 2.0, 1.0],
    ];
    let g = Grid::of(pts.iter().flatten().copied()).expect("a grid");
    let q = pts.map(|p| g.point(p));
    for a in 0..5 {
        for b in 0..5 {
            for c in 0..5 {
                for d in 0..5 {
                    assert_eq!(
                        Grid::orient3d(q[a], q[b], q[c], q[d]),
                        Float::orient3d(pts[a], pts[b], pts[c], pts[d])
                    );
                }
                for k in 0..3 {
                    assert_eq!(
                        Grid::orient2d(q[a], q[b], q[c], k),
                        Float::orient2d(pts[a], pts[b], pts[c], k)
                    );
                }
                let t = [q[a], q[b], q[c]];
                let f = [pts[a], pts[b], pts[c]];
                assert_eq!(Grid::axis(&Grid::plane(&t), &t), Float::axis(&(), &f));
                for d in 0..5 {
                    assert_eq!(
                        Grid::side(&Grid::plane(&t), &t, q[d]),
                        Float::orient3d(f[0], f[1], f[2], pts[d])
                    );
                }
            }
        }
    }
}

/// A coordinate from a few values, so that coplanar and collinear corners are common (the
/// tests scale them by 1/2, a grid, or by 1/10, not one: the float kernel).
fn coordinate() -> impl Strategy<Value = f64> {
    (-3i32..=3).prop_map(f64::from)
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [coordinate(), coordinate(), coordinate()]
}

/// Two triangles' indices, sharing 0 to 3 vertices at any corners (with the shared
/// corners at one position), or with an index repeated.
/// Two triangles: indices and corners of each.
type Pair = ([u32; 3], [[f64; 3]; 3], [u32; 3], [[f64; 3]; 3]);

fn pair() -> impl Strategy<Value = Pair> {
    (
        [point(), point(), point()],
        [point(), point(), point()],
        0usize..=3,
        Just(vec![0usize, 1, 2]).prop_shuffle(),
        any::<bool>(),
        0.0f64..1.0,
    )
        .prop_map(|(pa, mut pb, n, perm, flip, degenerate)| {
            let va = [0, 1, 2];
            let mut vb = [3, 4, 5];
            // Corner perm[c] of b is corner c of a, for the first n corners.
            for c in 0..n {
                vb[perm[c]] = va[c];
                pb[perm[c]] = pa[c];
            }
            if flip {
                vb.swap(0, 1);
                pb.swap(0, 1);
            }
            if degenerate < 0.02 {
                vb[2] = vb[1];
            }
            (va, pa, vb, pb)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20000))]

    #[test]
    fn pair_tests_agree_with_the_naive_twin(
        (va, pa, vb, pb) in pair(),
        scale in prop_oneof![Just(0.5), Just(0.1), Just(1.0)],
    ) {
        let s = |t: [[f64; 3]; 3]| t.map(|p| p.map(|x| x * scale));
        all_agree(va, s(pa), vb, s(pb));
        all_agree(vb, s(pb), va, s(pa));
    }

    #[test]
    fn triangle_and_segment_tests_agree_with_the_naive_twin(
        a in [point(), point(), point()],
        b in [point(), point(), point()],
    ) {
        prop_assert_eq!(triangles_meet(&a, &b), naive::triangles_meet(&a, &b));
        prop_assert_eq!(
            segment_meets_triangle(b[0], b[1], &a),
            naive::segment_meets_triangle(b[0], b[1], &a)
        );
        let g = Grid::of(a.iter().chain(&b).flatten().copied()).expect("small integers");
        let (ga, gb) = (a.map(|p| g.point(p)), b.map(|p| g.point(p)));
        let (ta, tb) = (Tri::<Grid>::new([0, 1, 2], ga), Tri::<Grid>::new([3, 4, 5], gb));
        prop_assert_eq!(geometry::triangles_meet(&ta, &tb), naive::triangles_meet(&a, &b));
        prop_assert_eq!(
            geometry::segment_meets_triangle(gb[0], gb[1], &ta, None),
            naive::segment_meets_triangle(b[0], b[1], &a)
        );
    }

    #[test]
    fn a_search_finds_the_pairs_of_the_naive_test(
        points in proptest::collection::vec(point(), 4..40),
        faces in proptest::collection::vec([0usize..1000, 0usize..1000, 0usize..1000], 1..60),
        scale in prop_oneof![Just(0.5), Just(0.1)],
    ) {
        let positions: Vec<[f64; 3]> =
            points.iter().map(|p| p.map(|x| x * scale)).collect();
        let n = positions.len();
        let triangles: Vec<[u32; 3]> =
            faces.iter().map(|f| f.map(|v| (v % n) as u32)).collect();
        let store = Store::in_memory();
        let got = self_intersections_of((&positions).into(), &triangles, &store);
        let mut want = SelfIntersections::default();
        let mut first = None;
        for i in 0..triangles.len() {
            for j in i + 1..triangles.len() {
                let (ti, tj) = (triangles[i], triangles[j]);
                let corners = |t: [u32; 3]| t.map(|v| positions[v as usize]);
                if let Some(s) = naive::intersecting(&ti, &corners(ti), &tj, &corners(tj)) {
                    match s {
                        0 => want.pairs_sharing_no_vertex += 1,
                        1 => want.pairs_sharing_a_vertex += 1,
                        _ => want.pairs_sharing_an_edge += 1,
                    }
                    want.pairs += 1;
                    first = first.or(Some(([i as u32, j as u32], s)));
                }
            }
            let t = triangles[i].map(|v| positions[v as usize]);
            if !index_degenerate(&triangles[i]) && zero_area(&t) {
                want.zero_area_faces += 1;
                want.first_zero_area_face = want.first_zero_area_face.or(Some(i as u32));
            }
        }
        want.first_pair = first.map(|f| f.0);
        want.first_pair_shared_vertices = first.map(|f| f.1);
        prop_assert_eq!(got, want);
    }
}
