//! `hantun-gen` shapes have the genus they claim and are closed, manifold and consistently
//! oriented, with and without rotation and noise, by hantun's own analysis; and their core
//! curves (one per unit of genus, on each side) link as a dual pair.

use hantun::topology::analyze;
use hantun::Mesh;
use hantun_gen::{check, GridParams, KnotParams, Shape, TorusParams};

fn shapes() -> Vec<(String, Shape)> {
    let mut v: Vec<(String, Shape)> = vec![
        ("torus".into(), hantun_gen::torus(&TorusParams::default())),
        ("knot".into(), hantun_gen::knot(&KnotParams::default())),
        (
            "lattice 2x2x2".into(),
            hantun_gen::lattice(&GridParams::lattice(2, 2, 2)),
        ),
    ];
    for (a, b) in [(2, 1), (3, 1), (2, 2), (5, 1), (3, 3)] {
        v.push((
            format!("plate {a}x{b}"),
            hantun_gen::plate(&GridParams::plate(a, b)),
        ));
    }
    let mut out = Vec::new();
    for (name, s) in v {
        let mut rotated = s.clone();
        rotated.rotate(7);
        let mut noisy = rotated.clone();
        noisy.add_noise(0.1, 11);
        out.push((name.clone(), s));
        out.push((format!("{name} rotated"), rotated));
        out.push((format!("{name} rotated+noise"), noisy));
    }
    out
}

#[test]
fn generated_shapes_are_closed_manifold_oriented_surfaces_of_the_claimed_genus() {
    for (name, s) in shapes() {
        let mesh = Mesh {
            positions: s.positions.clone().into(),
            triangles: s.faces.clone().into(),
            polygons: s.faces.len() as u64,
        };
        let info = analyze(&mesh);
        assert_eq!(info.components, 1, "{name}");
        assert!(info.closed && info.manifold, "{name}: closed and manifold");
        assert_eq!(info.orientable, Some(true), "{name}");
        assert!(info.consistently_oriented, "{name}");
        assert_eq!(info.degenerate_faces + info.duplicate_faces, 0, "{name}");
        // Euler characteristic: 2 - 2g.
        assert_eq!(info.euler_characteristic, 2 - 2 * s.genus as i64, "{name}");
        assert_eq!(info.genus, Some(s.genus as u64), "{name}");
        assert_eq!(s.interior.len(), s.genus as usize, "{name}: interior cores");
        assert_eq!(s.exterior.len(), s.genus as usize, "{name}: exterior cores");
    }
}

#[test]
fn core_curves_are_a_dual_pair_and_lie_on_their_sides() {
    for (name, s) in shapes().into_iter().filter(|(n, _)| !n.contains("3x3")) {
        for (i, a) in s.interior.iter().enumerate() {
            for (j, b) in s.exterior.iter().enumerate() {
                let lk = check::linking_number(a, b);
                assert_eq!(
                    lk.rem_euclid(2),
                    (i == j) as i64,
                    "{name}: Lk(interior {i}, exterior {j}) = {lk}"
                );
            }
            assert!(
                check::point_inside(&s.positions, &s.faces, a[0]),
                "{name}: interior core {i}"
            );
        }
        for (j, b) in s.exterior.iter().enumerate() {
            assert!(
                !check::point_inside(&s.positions, &s.faces, b[0]),
                "{name}: exterior core {j}"
            );
        }
    }
}

#[test]
fn generated_ply_reads_back_through_the_memory_map() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = hantun_gen::lattice(&GridParams::lattice(3, 2, 2));
    s.rotate(3);
    for ascii in [false, true] {
        let path = dir.path().join(if ascii { "a.ply" } else { "b.ply" });
        s.write_ply(std::fs::File::create(&path).unwrap(), ascii)
            .unwrap();
        let mesh = hantun::input::read_mesh(&path).unwrap();
        assert_eq!(mesh.triangles, s.faces);
        let as_f32: Vec<[f64; 3]> = s
            .positions
            .iter()
            .map(|p| p.map(|c| c as f32 as f64))
            .collect();
        if ascii {
            // ASCII text round-trips float values within the printed precision.
            for (p, q) in mesh.positions.iter().zip(&as_f32) {
                for k in 0..3 {
                    assert!((p[k] - q[k]).abs() <= 1e-6 * q[k].abs().max(1.0));
                }
            }
        } else {
            assert_eq!(mesh.positions, as_f32);
        }
    }
}

#[test]
fn large_bodies_decode_in_parallel_and_still_name_the_first_bad_face() {
    // A body over the parallel threshold (1 MiB): about 170K triangles.
    let s = hantun_gen::lattice(&GridParams {
        a: 4,
        b: 4,
        c: 4,
        spacing: 16,
        thickness: 8,
    });
    let mut bytes = Vec::new();
    s.write_ply(&mut bytes, false).unwrap();
    assert!(bytes.len() > 2 << 20);
    let path = std::path::Path::new("big.ply");
    let mesh = hantun::input::read_bytes(&bytes, path, None).unwrap();
    assert_eq!(mesh.triangles, s.faces);
    // Corrupt two faces; the error must name the first one, whichever thread saw it.
    let body = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let faces_at = body + s.positions.len() * 12;
    for f in [150_000usize, 90_001] {
        let at = faces_at + f * 13 + 1;
        bytes[at..at + 4].copy_from_slice(&(-5i32).to_le_bytes());
    }
    match hantun::input::read_bytes(&bytes, path, None) {
        Err(hantun::Error::Input(e)) => {
            assert_eq!(e.element.to_string(), "face 90001");
            assert_eq!(
                e.position,
                hantun::error::Position::Byte((faces_at + 90_001 * 13) as u64)
            );
        }
        other => panic!("expected an input error, got {other:?}"),
    }
}
