//! Every generated shape, plain, rotated and noisy, must be a closed oriented
//! 2-manifold of the announced genus whose core curves satisfy the contract:
//! interior cores inside, exterior cores outside, neither touching the
//! surface, and `Lk(interior[i], exterior[j]) = δ_ij`.

mod common;

use common::{verify, verify_variants};
use hantun_gen::{knot, lattice, plate, torus, GridParams, KnotParams, Shape, TorusParams};

#[test]
fn verify_catches_broken_shapes() {
    let good = plate(&GridParams::plate(2, 1));
    verify(&good, true);
    let fails = |s: Shape| std::panic::catch_unwind(|| verify(&s, true)).is_err();
    let mut s = good.clone();
    s.exterior.swap(0, 1);
    assert!(fails(s), "Lk matrix permuted");
    let mut s = good.clone();
    s.exterior[0].reverse();
    assert!(fails(s), "Lk sign");
    let mut s = good.clone();
    s.interior[0] = s.exterior[0].clone();
    assert!(fails(s), "interior core outside");
    let mut s = good.clone();
    s.exterior[1] = s.interior[1]
        .iter()
        .map(|p| [p[0], p[1], p[2] + 0.2])
        .collect();
    assert!(fails(s), "exterior core through the solid");
    let mut s = good.clone();
    s.faces[5].swap(1, 2);
    assert!(fails(s), "flipped face");
    let mut s = good.clone();
    s.genus = 3;
    assert!(fails(s), "wrong genus");
}

#[test]
fn torus_shapes() {
    verify_variants(torus(&TorusParams {
        nu: 32,
        nv: 16,
        ..TorusParams::default()
    }));
    // Thick tube close to the limit, and a thin one.
    verify_variants(torus(&TorusParams {
        major: 1.0,
        minor: 0.75,
        nu: 32,
        nv: 16,
    }));
    verify_variants(torus(&TorusParams {
        major: 3.0,
        minor: 0.2,
        nu: 48,
        nv: 8,
    }));
}

#[test]
fn knot_shapes() {
    verify_variants(knot(&KnotParams {
        segments: 96,
        sides: 12,
        ..KnotParams::default()
    }));
    verify_variants(knot(&KnotParams {
        radius: KnotParams::MAX_RADIUS,
        segments: 128,
        sides: 6,
    }));
}

#[test]
fn plate_shapes() {
    verify_variants(plate(&GridParams::plate_default()));
    verify_variants(plate(&GridParams::plate(2, 2)));
    // Genus 2..=9 and other spacings.
    for (a, b) in [(2, 1), (4, 1), (5, 1), (3, 2), (7, 1), (4, 2), (3, 3)] {
        let s = plate(&GridParams::plate(a, b));
        assert_eq!(s.genus, a * b);
        verify(&s, true);
    }
    let thin = GridParams {
        spacing: 5,
        thickness: 1,
        ..GridParams::plate(3, 2)
    };
    verify_variants(plate(&thin));
    let fat = GridParams {
        spacing: 7,
        thickness: 4,
        ..GridParams::plate(2, 2)
    };
    verify_variants(plate(&fat));
    // `c` is ignored by the plate.
    let p = GridParams::lattice(2, 1, 3);
    assert_eq!(plate(&p), plate(&GridParams::plate(2, 1)));
}

#[test]
fn lattice_shapes() {
    verify_variants(lattice(&GridParams::lattice(1, 1, 1)));
    let s = lattice(&GridParams::default());
    assert_eq!(s.genus, 28);
    verify_variants(s);
    let odd = GridParams {
        spacing: 7,
        thickness: 3,
        ..GridParams::lattice(2, 1, 1)
    };
    verify_variants(lattice(&odd));
    let s = lattice(&GridParams::lattice(3, 3, 3));
    assert_eq!(s.genus, 81);
    verify(&s, true);
    verify(&lattice(&GridParams::lattice(1, 3, 2)), true);
}

#[test]
fn genus_zero_grids() {
    // A single node is a cube; a bar and a flat cross are spheres too.
    for (a, b, c) in [(0, 0, 0), (1, 0, 0), (0, 2, 0), (0, 0, 3)] {
        let s = lattice(&GridParams::lattice(a, b, c));
        assert_eq!(s.genus, 0);
        assert!(s.interior.is_empty() && s.exterior.is_empty());
        verify(&s, true);
    }
}

#[test]
fn million_triangle_lattice() {
    // The smallest 4x4x4 resolution with more than a million triangles.
    let p = GridParams {
        spacing: 40,
        thickness: 20,
        ..GridParams::lattice(4, 4, 4)
    };
    assert!(p.triangle_count() >= 1_000_000);
    let s = lattice(&p);
    assert_eq!(s.faces.len() as u64, p.triangle_count());
    assert_eq!(s.genus, 176);
    verify(&s, false);
}

#[test]
fn benchmark_parameters() {
    // The parameters documented for benchmarks give what they promise.
    let p = GridParams {
        spacing: 180,
        thickness: 90,
        ..GridParams::lattice(4, 4, 4)
    };
    assert!(p.triangle_count() >= 20_000_000, "{}", p.triangle_count());
    assert!(p.validate().is_ok());
}

#[test]
fn deterministic_transforms() {
    let base = lattice(&GridParams::lattice(1, 1, 1));
    let run = |rot: u64, noise: u64| {
        let mut s = base.clone();
        s.rotate(rot);
        s.add_noise(0.1, noise);
        s
    };
    assert_eq!(run(1, 2), run(1, 2));
    assert_ne!(run(1, 2), run(3, 2));
    assert_ne!(run(1, 2), run(1, 4));
    // Noise stays within the promised box and leaves the cores alone.
    let mut s = base.clone();
    let d = 0.2 * s.mean_edge_length();
    s.add_noise(0.2, 9);
    for (p, q) in s.positions.iter().zip(&base.positions) {
        for k in 0..3 {
            assert!((p[k] - q[k]).abs() <= d);
        }
    }
    assert_eq!(s.interior, base.interior);
    assert_eq!(s.exterior, base.exterior);
    // Rotation preserves distances.
    let mut r = base.clone();
    r.rotate(42);
    let len = |s: &Shape| s.mean_edge_length();
    assert!((len(&r) - len(&base)).abs() < 1e-12);
}

#[test]
fn invalid_parameters_are_reported() {
    assert!(TorusParams {
        minor: 0.8,
        ..TorusParams::default()
    }
    .validate()
    .is_err());
    assert!(TorusParams {
        nu: 2,
        ..TorusParams::default()
    }
    .validate()
    .is_err());
    assert!(KnotParams {
        radius: 0.5,
        ..KnotParams::default()
    }
    .validate()
    .is_err());
    assert!(KnotParams {
        segments: 10,
        ..KnotParams::default()
    }
    .validate()
    .is_err());
    assert!(TorusParams::default().validate().is_ok());
    assert!(KnotParams::default().validate().is_ok());
    assert!(GridParams::plate_default().validate().is_ok());
}

#[test]
#[should_panic(expected = "minor radius")]
fn invalid_torus_panics() {
    torus(&TorusParams {
        minor: 2.0,
        ..TorusParams::default()
    });
}

/// Splits a PLY file into header lines and body bytes.
fn split_header(bytes: &[u8]) -> (Vec<String>, &[u8]) {
    let marker = b"end_header\n";
    let end = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .expect("end_header")
        + marker.len();
    let header = std::str::from_utf8(&bytes[..end]).unwrap();
    (header.lines().map(str::to_owned).collect(), &bytes[end..])
}

fn header_count(header: &[String], element: &str) -> usize {
    header
        .iter()
        .find_map(|l| l.strip_prefix(&format!("element {element} ")))
        .expect("element line")
        .parse()
        .unwrap()
}

#[test]
fn ply_round_trip() {
    let mut s = plate(&GridParams::plate(2, 1));
    s.rotate(5);
    for ascii in [false, true] {
        let mut buf = Vec::new();
        s.write_ply(&mut buf, ascii).unwrap();
        let (header, body) = split_header(&buf);
        assert_eq!(header[0], "ply");
        let format = if ascii {
            "ascii"
        } else {
            "binary_little_endian"
        };
        assert_eq!(header[1], format!("format {format} 1.0"));
        let props: Vec<&str> = header
            .iter()
            .filter(|l| l.starts_with("property"))
            .map(String::as_str)
            .collect();
        assert_eq!(
            props,
            [
                "property float x",
                "property float y",
                "property float z",
                "property list uchar int vertex_indices"
            ]
        );
        let (nv, nf) = (
            header_count(&header, "vertex"),
            header_count(&header, "face"),
        );
        assert_eq!((nv, nf), (s.positions.len(), s.faces.len()));

        let (mut pos, mut faces) = (Vec::new(), Vec::new());
        if ascii {
            let text = std::str::from_utf8(body).unwrap();
            let mut lines = text.lines();
            for _ in 0..nv {
                let v: Vec<f32> = lines
                    .next()
                    .unwrap()
                    .split(' ')
                    .map(|x| x.parse().unwrap())
                    .collect();
                pos.push([v[0], v[1], v[2]]);
            }
            for _ in 0..nf {
                let v: Vec<u32> = lines
                    .next()
                    .unwrap()
                    .split(' ')
                    .map(|x| x.parse().unwrap())
                    .collect();
                assert_eq!(v[0], 3);
                faces.push([v[1], v[2], v[3]]);
            }
            assert!(lines.next().is_none());
        } else {
            assert_eq!(body.len(), 12 * nv + 13 * nf);
            let f32_at = |o: usize| f32::from_le_bytes(body[o..o + 4].try_into().unwrap());
            for i in 0..nv {
                pos.push([f32_at(12 * i), f32_at(12 * i + 4), f32_at(12 * i + 8)]);
            }
            let faces_at = &body[12 * nv..];
            for i in 0..nf {
                let r = &faces_at[13 * i..13 * i + 13];
                assert_eq!(r[0], 3);
                let idx = |k: usize| {
                    i32::from_le_bytes(r[1 + 4 * k..5 + 4 * k].try_into().unwrap()) as u32
                };
                faces.push([idx(0), idx(1), idx(2)]);
            }
        }
        for (p, q) in pos.iter().zip(&s.positions) {
            for k in 0..3 {
                assert_eq!(p[k], q[k] as f32);
            }
        }
        assert_eq!(faces, s.faces);
    }
}

#[test]
fn cores_json_shape() {
    let s = plate(&GridParams::plate(2, 1));
    let v: serde_json::Value = serde_json::from_str(&s.cores_json()).unwrap();
    assert_eq!(v["shape"], "plate");
    assert_eq!(v["genus"], 2);
    for key in ["interior", "exterior"] {
        let curves = v[key].as_array().unwrap();
        assert_eq!(curves.len(), 2);
        let want = if key == "interior" {
            &s.interior
        } else {
            &s.exterior
        };
        for (c, w) in curves.iter().zip(want) {
            let pts: Vec<[f64; 3]> = serde_json::from_value(c.clone()).unwrap();
            assert_eq!(&pts, w);
        }
    }
}
