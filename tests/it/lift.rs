//! Step 3: the lifted and dual loops are closed walks on mesh edges and together a basis of
//! H1(M), checked against the generator's core curves: a set of 2g loops is a basis exactly
//! when the 2g x 2g matrix of its Z2 linking numbers with the exterior and interior core
//! curves is invertible (H1(M) = H1(I) + H1(O), each detected by linking with the other
//! side's cores).

use hantun::loops;
use hantun::reeb::{self, sweep};
use hantun::topology::{components, surface::Surface};
use hantun::Mesh;
use hantun_gen::{check, GridParams, KnotParams, Shape, TorusParams};

/// Rank over Z2 of rows given as bit vectors (at most 128 columns).
pub fn z2_rank(mut rows: Vec<u128>) -> usize {
    let mut rank = 0;
    for bit in 0..128 {
        let Some(p) = rows.iter().position(|r| r >> bit & 1 == 1) else {
            continue;
        };
        let pivot = rows.swap_remove(p);
        for r in rows.iter_mut() {
            if *r >> bit & 1 == 1 {
                *r ^= pivot;
            }
        }
        rank += 1;
    }
    rank
}

/// The Z2 linking vector of a closed walk against the exterior cores (low bits) and the
/// interior cores (high bits).
pub fn core_linking(s: &Shape, walk_positions: &[[f64; 3]]) -> u128 {
    let g = s.genus as usize;
    let mut bits = 0u128;
    for (j, c) in s.exterior.iter().enumerate() {
        bits |= ((check::linking_number(walk_positions, c).rem_euclid(2)) as u128) << j;
    }
    for (j, c) in s.interior.iter().enumerate() {
        bits |= ((check::linking_number(walk_positions, c).rem_euclid(2)) as u128) << (g + j);
    }
    bits
}

fn is_closed_walk(s: &Surface, w: &[u32]) -> bool {
    !w.is_empty() && (0..w.len()).all(|i| s.neighbours(w[i]).contains(&w[(i + 1) % w.len()]))
}

fn shapes() -> Vec<Shape> {
    let mut v = vec![
        hantun_gen::torus(&TorusParams::default()),
        hantun_gen::knot(&KnotParams::default()),
        hantun_gen::plate(&GridParams::plate(3, 1)),
        hantun_gen::plate(&GridParams::plate(2, 2)),
        hantun_gen::lattice(&GridParams::lattice(1, 1, 1)),
    ];
    let extra: Vec<Shape> = v
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let mut s = s.clone();
            s.rotate(100 + i as u64);
            s.add_noise(0.1, 3);
            s
        })
        .collect();
    v.extend(extra);
    v
}

#[test]
fn lifted_and_dual_loops_are_a_basis_of_h1() {
    for shape in shapes() {
        let mesh = Mesh {
            polygons: shape.faces.len() as u64,
            positions: shape.positions.clone().into(),
            triangles: shape.faces.clone().into(),
        };
        let labels = components(&mesh);
        for dir in [reeb::DEFAULT_DIRECTION, [0.0, 0.0, 1.0], [0.3, -0.9, 0.1]] {
            let name = format!("{} g{} {dir:?}", shape.name, shape.genus);
            // In the direction's sweep order, as the pipeline extracts it.
            let surface = Surface::extract_ordered(&mesh, &labels, 0, "t".as_ref(), dir).unwrap();
            let (graph, _) = sweep::run(&surface);
            let cycles = loops::cycle_basis(&graph);
            assert_eq!(cycles.len(), shape.genus as usize, "{name}");
            let initial = loops::lift(&surface, &graph, &cycles);
            let mut rows = Vec::new();
            for (i, w) in initial.lifted.iter().chain(&initial.dual).enumerate() {
                assert!(
                    is_closed_walk(&surface, w),
                    "{name}: loop {i} is a closed walk"
                );
                let poly: Vec<[f64; 3]> = w
                    .iter()
                    .map(|&v| surface.positions.get(v as usize))
                    .collect();
                rows.push(core_linking(&shape, &poly));
            }
            for (i, w) in initial.lifted.iter().enumerate() {
                // Both loops pass through their saddle p_i (the lift may dip a little below
                // it where it follows a contour's lower side to a node).
                assert!(
                    w.contains(&initial.saddles[i]),
                    "{name}: lift {i} passes its saddle"
                );
                assert!(
                    initial.dual[i].contains(&initial.saddles[i]),
                    "{name}: dual {i} passes its saddle"
                );
            }
            assert_eq!(
                z2_rank(rows),
                2 * shape.genus as usize,
                "{name}: a basis of H1(M)"
            );
        }
    }
}
