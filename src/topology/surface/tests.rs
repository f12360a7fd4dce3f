//! Unit tests of the extraction, the fast path against the general one.

use super::orient::{lowest_inward, reverse_rings, volume};
use super::*;

fn tetra() -> Mesh {
    Mesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ]
        .into(),
        // Inward-facing and one face flipped: both must be repaired.
        triangles: vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [0, 3, 2]].into(),
        polygons: 4,
    }
}

#[test]
fn height_keys_order_as_total_cmp_and_invert() {
    let hs = [
        f64::NEG_INFINITY,
        -3.5,
        -0.0,
        0.0,
        1e-300,
        2.0,
        f64::INFINITY,
    ];
    for w in hs.windows(2) {
        assert!(height_key(w[0]) < height_key(w[1]));
    }
    for h in hs {
        assert_eq!(key_height(height_key(h)).to_bits(), h.to_bits());
    }
}

#[test]
fn orients_outward_and_links_counter_clockwise() {
    let mesh = tetra();
    let labels = crate::topology::components(&mesh);
    let s = Surface::extract(&mesh, &labels, 0, "t".as_ref()).unwrap();
    assert_eq!(s.reoriented_faces, 1);
    assert_eq!(s.genus(), 0);
    // Face (0, 2, 1) is outward (normal -z); around 0 seen from outside, 2 then 1.
    for t in &s.triangles {
        let [a, b, c] = t.map(|v| s.positions.get(v as usize));
        let n = [
            (b[1] - a[1]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[1] - a[1]),
            (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]),
            (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]),
        ];
        let centroid = [0.25; 3];
        let out = (0..3).map(|k| n[k] * (a[k] - centroid[k])).sum::<f64>();
        assert!(out > 0.0, "face {t:?} points inward");
    }
    for v in 0..4u32 {
        let nb = s.neighbours(v);
        assert_eq!(nb.len(), 3);
        for k in 0..3 {
            let (x, y) = (nb[k], nb[(k + 1) % 3]);
            assert!(s.triangles.iter().any(|t| {
                (0..3).any(|r| t[r] == v && t[(r + 1) % 3] == x && t[(r + 2) % 3] == y)
            }));
        }
        for h in s.half_edges(v) {
            let w = s.link[h as usize];
            assert!(s.neighbours(w).contains(&v));
        }
    }
}

/// Two outward tetrahedra and a vertex of no face; the second tetrahedron's first face
/// comes first in the file, so it is component 0.
fn two_tetrahedra() -> Mesh {
    let mut positions = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [9.0, 9.0, 9.0],
    ];
    positions.extend([
        [5.0, 0.0, 0.0],
        [6.0, 0.0, 0.0],
        [5.0, 1.0, 0.0],
        [5.0, 0.0, 1.0],
    ]);
    let t = |o: u32| {
        [
            [o, o + 2, o + 1],
            [o, o + 1, o + 3],
            [o + 1, o + 2, o + 3],
            [o, o + 3, o + 2],
        ]
    };
    let (a, b) = (t(0), t(5));
    Mesh {
        positions: positions.into(),
        triangles: vec![b[0], a[0], a[1], a[2], b[1], a[3], b[2], [4, 4, 1], b[3]].into(),
        polygons: 9,
    }
}

#[test]
fn extract_all_keeps_the_faces_of_the_triangle_list() {
    // Outward and inward (every face flipped): the rings-only extraction orients as the
    // general path with its triangle list does, and its faces are that list's.
    let mut flipped = two_tetrahedra();
    for t in flipped.triangles.iter_mut() {
        t.swap(1, 2);
    }
    let dir = [0.3, 0.5, 0.8];
    for mesh in [two_tetrahedra(), flipped] {
        let rings = Surface::extract_all(&mesh, "t".as_ref(), dir).unwrap();
        let labels = crate::topology::components(&mesh);
        assert_eq!(rings.len(), labels.count as usize);
        for (c, a) in rings.iter().enumerate() {
            let b = Surface::extract_ordered(&mesh, &labels, c as u32, "t".as_ref(), dir).unwrap();
            assert!(a.triangles.is_empty());
            assert_eq!(a.global, b.global);
            assert_eq!(a.face_count(), b.triangles.len());
            // The same faces, each from its smallest vertex (the list's order may differ).
            let mut faces: Vec<[u32; 3]> = a.faces().collect();
            let mut listed: Vec<[u32; 3]> = b
                .triangles
                .iter()
                .map(|t| {
                    let k = (0..3).min_by_key(|&k| t[k]).unwrap();
                    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
                })
                .collect();
            faces.sort_unstable();
            listed.sort_unstable();
            assert_eq!(faces, listed);
            // Outward: a positive enclosed volume.
            assert!(volume(a.positions.points(), a.faces()) > 0.0);
        }
    }
}

#[test]
fn all_components_at_once_are_the_components_one_by_one() {
    let mesh = two_tetrahedra();
    let all = Surface::extract_all(&mesh, "t".as_ref(), [0.3, 0.5, 0.8]).unwrap();
    assert_eq!(all.len(), 2);
    // Component 0 holds the first face's vertices (5..9); the unused vertex 4 is nowhere.
    let mut g0: Vec<u32> = all[0].global.to_vec();
    g0.sort_unstable();
    assert_eq!(g0, [5, 6, 7, 8]);
    assert!(all.iter().all(|s| !s.global.contains(&4)));
    let labels = crate::topology::components(&mesh);
    for (c, s) in all.iter().enumerate() {
        // Local ids in height order: the heights do not decrease.
        let h: Vec<f64> = s
            .positions
            .points()
            .iter()
            .map(|p| 0.3 * p[0] + 0.5 * p[1] + 0.8 * p[2])
            .collect();
        assert!(h.windows(2).all(|w| w[0] <= w[1]), "{h:?}");
        let one = Surface::extract_ordered(&mesh, &labels, c as u32, "t".as_ref(), [0.3, 0.5, 0.8])
            .unwrap();
        assert_eq!(s.global, one.global);
        assert_eq!(s.positions, one.positions);
        assert_eq!(s.link_start, one.link_start);
        assert_eq!(s.genus(), 0);
        // The same cyclic rings (the general path may start them elsewhere).
        for v in 0..4u32 {
            let (a, b) = (s.neighbours(v), one.neighbours(v));
            let k = b.iter().position(|&x| x == a[0]).unwrap();
            let turned: Vec<u32> = b[k..].iter().chain(&b[..k]).copied().collect();
            assert_eq!(a, &turned[..]);
        }
    }
}

#[test]
fn the_measured_edge_span_is_the_largest_edge_of_one_component() {
    let mesh = hantun_gen::torus(&hantun_gen::TorusParams::default());
    let mesh = Mesh {
        positions: mesh.positions.into(),
        triangles: mesh.faces.into(),
        polygons: 0,
    };
    let dir = [0.3, 0.5, 0.8];
    let s = Surface::extract_all(&mesh, "t".as_ref(), dir).unwrap();
    let largest = (0..s[0].vertex_count() as u32)
        .flat_map(|v| s[0].neighbours(v).iter().map(move |&w| w.saturating_sub(v)))
        .max()
        .unwrap();
    assert!(largest > 1);
    assert_eq!(s[0].span, Some(largest));
    // The general path leaves it to a pass over the rings, with the same answer.
    let labels = crate::topology::components(&mesh);
    let g = Surface::extract_ordered(&mesh, &labels, 0, "t".as_ref(), dir).unwrap();
    assert_eq!((g.span, g.edge_span()), (None, largest));
}

#[test]
fn owned_extraction_is_the_borrowed_one_and_gives_back_a_failing_mesh() {
    let mut mesh = two_tetrahedra();
    // A degenerate face between the others: left out, and put back on failure.
    mesh.triangles.push([6, 1, 6]);
    mesh.triangles.swap(3, 9);
    let dir = [0.3, 0.5, 0.8];
    let borrowed = Surface::extract_all(&mesh, "t".as_ref(), dir).unwrap();
    let owned = Surface::extract_all_closed_owned(mesh.clone().into(), dir).unwrap();
    assert_eq!(owned.len(), borrowed.len());
    for (a, b) in owned.iter().zip(&borrowed) {
        assert_eq!(a.global, b.global);
        assert_eq!(a.positions, b.positions);
        assert_eq!(a.link_start, b.link_start);
        assert_eq!(a.link, b.link);
        // The measured span bounds every edge's (two components: a bound, not the value).
        for v in 0..a.vertex_count() as u32 {
            for &w in a.neighbours(v) {
                assert!(w <= v || w - v <= a.edge_span(), "{v} {w}");
            }
        }
    }
    // Open (a face gone), and with a face against its neighbours: the same mesh back.
    let mut open = mesh.clone();
    open.triangles = open
        .triangles
        .iter()
        .copied()
        .filter(|t| t[0] != 6)
        .collect();
    let mut flipped = mesh;
    flipped.triangles[5].swap(0, 1);
    for m in [open, flipped] {
        let back = Surface::extract_all_closed_owned(m.clone().into(), dir).unwrap_err();
        assert_eq!(*back, m);
    }
}

#[test]
fn the_lowest_vertex_decides_the_orientation_only_when_it_is_certain() {
    // Inward (every face flipped), one component: the lowest vertex decides, and
    // outward it is after all (the volume, computed here, is positive).
    let mut mesh = tetra();
    mesh.triangles = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]].into();
    let dir = [0.3, 0.5, 0.8];
    let mut inward = mesh.clone();
    for t in inward.triangles.iter_mut() {
        t.swap(1, 2);
    }
    let signed = |s: &Surface| {
        s.faces()
            .map(|f| {
                let [a, b, c] = f.map(|v| s.positions.get(v as usize));
                let (u, w) = (
                    [0, 1, 2].map(|k| b[k] - a[k]),
                    [0, 1, 2].map(|k| c[k] - a[k]),
                );
                let n = [
                    u[1] * w[2] - u[2] * w[1],
                    u[2] * w[0] - u[0] * w[2],
                    u[0] * w[1] - u[1] * w[0],
                ];
                (0..3).map(|k| n[k] * a[k]).sum::<f64>()
            })
            .sum::<f64>()
    };
    for m in [&mesh, &inward] {
        let s = &Surface::extract_all(m, "t".as_ref(), dir).unwrap()[0];
        assert!(signed(s) > 0.0);
        let mag = 1.6;
        let at = |link: &[u32]| lowest_inward(s.positions.points(), &s.link_start, link, dir, mag);
        assert_eq!(at(&s.link), Some(false));
        let mut flipped = s.link.clone();
        reverse_rings(&s.link_start, &mut flipped);
        assert_eq!(at(&flipped), Some(true));
    }
    // A torus, tilted: the same.
    let torus = hantun_gen::torus(&hantun_gen::TorusParams::default());
    let torus = Mesh {
        positions: torus.positions.into(),
        triangles: torus.faces.into(),
        polygons: 0,
    };
    let s = &Surface::extract_all(&torus, "t".as_ref(), dir).unwrap()[0];
    assert!(signed(s) > 0.0);
    let mag = s
        .positions
        .to_vec()
        .iter()
        .map(|p| (0..3).map(|k| (p[k] * dir[k]).abs()).sum::<f64>())
        .fold(0.0, f64::max);
    assert_eq!(
        lowest_inward(s.positions.points(), &s.link_start, &s.link, dir, mag),
        Some(false)
    );
    // The two lowest vertices at one height (a square's side along the sweep's normal
    // plane): no decision, the volume decides.
    let s = &Surface::extract_all(&mesh, "t".as_ref(), [0.0, 0.0, 1.0]).unwrap()[0];
    assert_eq!(
        lowest_inward(
            s.positions.points(),
            &s.link_start,
            &s.link,
            [0.0, 0.0, 1.0],
            1.0
        ),
        None
    );
    // Far from the origin, a tiny tetrahedron is lost in the roundings of the heights.
    let o = 1e9;
    let far: Vec<[f64; 3]> = mesh
        .positions
        .iter()
        .map(|p| p.map(|x| o + 1e-6 * x))
        .collect();
    let far = Mesh {
        positions: far.into(),
        ..mesh.clone()
    };
    let s = &Surface::extract_all(&far, "t".as_ref(), dir).unwrap()[0];
    assert_eq!(
        lowest_inward(s.positions.points(), &s.link_start, &s.link, dir, 1.6 * o),
        None
    );
}

#[test]
fn all_at_once_refuses_an_open_surface_as_one_by_one_does() {
    let mut mesh = two_tetrahedra();
    mesh.triangles.pop();
    let e = Surface::extract_all(&mesh, "t".as_ref(), [0.3, 0.5, 0.8]).unwrap_err();
    assert!(e.to_string().contains("boundary"), "{e}");
}

#[test]
fn open_surfaces_are_refused_with_the_edge() {
    let mut mesh = tetra();
    mesh.triangles.pop();
    let labels = crate::topology::components(&mesh);
    let e = Surface::extract(&mesh, &labels, 0, "t".as_ref()).unwrap_err();
    assert!(e.to_string().contains("boundary"), "{e}");
}
