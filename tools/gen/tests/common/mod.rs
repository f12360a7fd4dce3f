//! Checks shared by the integration tests: the contract of a generated shape.

// Each test crate uses its own subset of these helpers.
#![allow(dead_code)]

use hantun_gen::check::{self, linking_number};
use hantun_gen::Shape;

/// Checks everything the contract promises about `s`. With `probe_all`
/// false, only a sample of core points is tested for inside/outside and the
/// segment-surface test is skipped (for big meshes, where each probe is
/// linear in the number of triangles).
pub fn verify(s: &Shape, probe_all: bool) {
    let what = format!("{} (genus {})", s.name, s.genus);
    let topo =
        check::topology(s.positions.len(), &s.faces).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(topo.components, 1, "{what}");
    assert_eq!(topo.genus, s.genus as u64, "{what}");
    assert_eq!(topo.euler, 2 - 2 * s.genus as i64, "{what}");
    assert!(
        check::signed_volume(&s.positions, &s.faces) > 0.0,
        "{what}: faces point inward"
    );

    let g = s.genus as usize;
    assert_eq!(s.interior.len(), g, "{what}");
    assert_eq!(s.exterior.len(), g, "{what}");
    for i in 0..g {
        for j in 0..g {
            let lk = linking_number(&s.interior[i], &s.exterior[j]);
            assert_eq!(
                lk,
                (i == j) as i64,
                "{what}: Lk(interior[{i}], exterior[{j}])"
            );
        }
    }

    // Big meshes: only the first point of about eight curves of each kind
    // (a ray cast is linear in the number of triangles).
    let (curve_step, point_step) = if probe_all {
        (1, 1)
    } else {
        (g / 8 + 1, usize::MAX)
    };
    let inside = |p| check::point_inside(&s.positions, &s.faces, p);
    for (k, c) in s.interior.iter().enumerate() {
        assert!(c.len() >= 3, "{what}: interior[{k}] too short");
        if k % curve_step == 0 {
            for p in c.iter().step_by(point_step) {
                assert!(inside(*p), "{what}: interior[{k}] point {p:?} outside");
            }
        }
    }
    for (k, c) in s.exterior.iter().enumerate() {
        assert!(c.len() >= 3, "{what}: exterior[{k}] too short");
        if k % curve_step == 0 {
            for p in c.iter().step_by(point_step) {
                assert!(!inside(*p), "{what}: exterior[{k}] point {p:?} inside");
            }
        }
    }
    if probe_all {
        for (k, c) in s.interior.iter().chain(&s.exterior).enumerate() {
            assert!(
                !check::polyline_hits_surface(&s.positions, &s.faces, c),
                "{what}: core {k} touches the surface"
            );
        }
    }
}

/// The shape as generated, rotated, noisy, and rotated then noisy.
pub fn variants(s: Shape) -> Vec<Shape> {
    let mut rotated = s.clone();
    rotated.rotate(7);
    let mut noisy = s.clone();
    noisy.add_noise(0.1, 11);
    let mut both = rotated.clone();
    both.add_noise(0.1, 3);
    vec![s, rotated, noisy, both]
}

pub fn verify_variants(s: Shape) {
    for v in variants(s) {
        verify(&v, true);
    }
}
