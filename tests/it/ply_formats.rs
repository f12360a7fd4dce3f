//! The readers: the same mesh in every PLY encoding and layout, and in OFF, reads to the
//! same arrays; malformed files give errors that say where.

use std::path::Path;

use hantun::error::{Error, Position};
use hantun::input::read_bytes;
use ply_rs::ply::{Encoding, ScalarType};

use super::util::{fan, quad_torus, write_ply, PlyLayout};

fn layouts() -> Vec<(&'static str, PlyLayout)> {
    let l = |encoding, coord, count, index, list_name, extras| PlyLayout {
        encoding,
        coord,
        count,
        index,
        list_name,
        extras,
    };
    use Encoding::*;
    use ScalarType::*;
    vec![
        (
            "ascii float",
            l(Ascii, Float, UChar, Int, "vertex_indices", false),
        ),
        (
            "ascii double extras",
            l(Ascii, Double, UShort, UInt, "vertex_index", true),
        ),
        (
            "le float",
            l(
                BinaryLittleEndian,
                Float,
                UChar,
                Int,
                "vertex_indices",
                false,
            ),
        ),
        (
            "le double extras ushort",
            l(
                BinaryLittleEndian,
                Double,
                UShort,
                UInt,
                "vertex_indices",
                true,
            ),
        ),
        (
            "le float uint uint",
            l(BinaryLittleEndian, Float, UInt, UInt, "vertex_index", true),
        ),
        (
            "le ushort indices",
            l(
                BinaryLittleEndian,
                Float,
                UChar,
                UShort,
                "vertex_indices",
                true,
            ),
        ),
        (
            "be float",
            l(BinaryBigEndian, Float, UChar, Int, "vertex_indices", false),
        ),
        (
            "be double extras",
            l(BinaryBigEndian, Double, UInt, Int, "vertex_indices", true),
        ),
        (
            "be ushort uint",
            l(BinaryBigEndian, Float, UShort, UInt, "vertex_index", true),
        ),
    ]
}

#[test]
fn every_ply_layout_reads_to_identical_arrays() {
    let (positions, faces) = quad_torus();
    let expected = fan(&faces);
    for (name, layout) in layouts() {
        let bytes = write_ply(&positions, &faces, &layout);
        let mesh =
            read_bytes(&bytes, Path::new(name), None).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(mesh.positions, positions, "{name}: positions");
        assert_eq!(mesh.triangles, expected, "{name}: triangles");
        assert_eq!(mesh.polygons, faces.len() as u64, "{name}: polygon count");
    }
}

#[test]
fn compact_reads_keep_the_values_in_single_precision_where_exact() {
    use hantun::mesh::Positions;
    use hantun::storage::Store;
    let dir = tempfile::tempdir().unwrap();
    let (positions, faces) = quad_torus();
    let expected = fan(&faces);
    let store = Store::in_memory();
    for (name, layout) in layouts() {
        let path = dir.path().join("m.ply");
        std::fs::write(&path, write_ply(&positions, &faces, &layout)).unwrap();
        let (mesh, _) = hantun::input::read_compact(&path, None, &store)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        // Eighths are floats exactly, whatever type the file stores them in.
        assert!(matches!(mesh.positions, Positions::Single(_)), "{name}");
        assert_eq!(mesh.positions.to_vec(), positions, "{name}: positions");
        assert_eq!(mesh.triangles, expected, "{name}: triangles");
        assert_eq!(mesh.polygons, faces.len() as u64, "{name}: polygon count");
    }
    // A tenth is no float: double precision, the same values as the plain read.
    let mut tenth = positions.clone();
    tenth[5][1] = 0.1;
    for (name, layout) in layouts() {
        let path = dir.path().join("m.ply");
        std::fs::write(&path, write_ply(&tenth, &faces, &layout)).unwrap();
        let (mesh, _) = hantun::input::read_compact(&path, None, &store).unwrap();
        let single = layout.coord == ScalarType::Float;
        // Stored as a float, 0.1 is the float nearest it, which narrows exactly.
        assert_eq!(
            matches!(mesh.positions, Positions::Single(_)),
            single,
            "{name}"
        );
        let plain = hantun::input::read_mesh(&path).unwrap();
        assert_eq!(mesh.positions.to_vec(), plain.positions.to_vec(), "{name}");
    }
    // A coordinate that is not finite is named by the compact read as well.
    let path = dir.path().join("bad.ply");
    let mut bytes = le_plain();
    let at = body_start(&bytes) + 7 * 12 + 4;
    bytes[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    std::fs::write(&path, bytes).unwrap();
    match hantun::input::read_compact(&path, None, &store) {
        Err(Error::Input(e)) => assert_eq!(e.element.to_string(), "vertex 7"),
        other => panic!("expected an input error, got {other:?}"),
    }
}

#[test]
fn off_reads_to_the_same_arrays_as_ply() {
    let (positions, faces) = quad_torus();
    let mut off = format!("OFF\n# a comment\n{} {} 0\n", positions.len(), faces.len());
    for p in &positions {
        off.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
    }
    for f in &faces {
        let idx: Vec<String> = f.iter().map(|v| v.to_string()).collect();
        // Trailing color values, as COFF-style writers add.
        off.push_str(&format!("{} {} 255 0 0\n", f.len(), idx.join(" ")));
    }
    let mesh = read_bytes(off.as_bytes(), Path::new("t.off"), None).unwrap();
    assert_eq!(mesh.positions, positions);
    assert_eq!(mesh.triangles, fan(&faces));
}

fn input_error(bytes: &[u8]) -> hantun::error::InputError {
    match read_bytes(bytes, Path::new("bad.ply"), None) {
        Err(Error::Input(e)) => *e,
        Err(other) => panic!("expected an input error, got {other}"),
        Ok(m) => panic!("expected an error, read {} vertices", m.positions.len()),
    }
}

fn le_plain() -> Vec<u8> {
    super::util::torus_ply_le()
}

fn body_start(bytes: &[u8]) -> usize {
    let tag = b"end_header\n";
    bytes.windows(tag.len()).position(|w| w == tag).unwrap() + tag.len()
}

#[test]
fn truncated_binary_body_names_the_record_and_byte() {
    let bytes = le_plain();
    let body = body_start(&bytes);
    // Cut inside the vertex block (24 vertices of 12 bytes): vertex 10 is incomplete.
    let cut = &bytes[..body + 10 * 12 + 5];
    let e = input_error(cut);
    assert_eq!(e.element.name, "vertex");
    assert_eq!(e.element.index, Some(10));
    assert_eq!(e.position, Position::Byte((body + 120) as u64));
    // Cut inside the face block: face 3 (13 bytes per quad record) is incomplete.
    let faces_at = body + 24 * 12;
    let e = input_error(&bytes[..faces_at + 3 * 17 + 2]);
    assert_eq!(e.element.name, "face");
    assert_eq!(e.element.index, Some(3));
    assert_eq!(e.position, Position::Byte((faces_at + 3 * 17) as u64));
}

#[test]
fn out_of_range_corner_is_named() {
    let mut bytes = le_plain();
    let faces_at = body_start(&bytes) + 24 * 12;
    // Face 2, corner 1 := 999.
    let at = faces_at + 2 * 17 + 1 + 4;
    bytes[at..at + 4].copy_from_slice(&999i32.to_le_bytes());
    let e = input_error(&bytes);
    assert_eq!(e.element.name, "face");
    assert_eq!(e.element.index, Some(2));
    assert!(e.reason.contains("999"), "{}", e.reason);
}

#[test]
fn nan_coordinate_is_refused() {
    // A NaN, and an infinity later in the file (the fast decoder of float records checks
    // each one as it reads it).
    for (vertex, axis, value) in [(5, 1, f32::NAN), (17, 2, f32::NEG_INFINITY)] {
        let mut bytes = le_plain();
        let at = body_start(&bytes) + vertex * 12 + axis * 4;
        bytes[at..at + 4].copy_from_slice(&value.to_le_bytes());
        let e = input_error(&bytes);
        assert_eq!(e.element.to_string(), format!("vertex {vertex}"));
        assert!(e.reason.contains("finite"), "{}", e.reason);
    }
}

#[test]
fn a_non_finite_coordinate_deep_in_a_large_file_is_named() {
    // More than a megabyte of vertex records, which decode in parallel chunks.
    let n = 100_000u32;
    let mut bytes = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes();
    for i in 0..n {
        let x = if i == 77_777 { f32::INFINITY } else { i as f32 };
        for c in [x, 0.5, -0.25] {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    bytes.push(3);
    for v in [0i32, 1, 2] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    let e = input_error(&bytes);
    assert_eq!(e.element.to_string(), "vertex 77777");
    assert!(e.reason.contains("finite"), "{}", e.reason);
}

#[test]
fn a_header_that_lies_about_counts_allocates_nothing_and_fails() {
    let bytes = le_plain();
    let text = String::from_utf8_lossy(&bytes[..body_start(&bytes)])
        .replace("element face 24", "element face 4000000000");
    let mut lying = text.into_bytes();
    lying.extend_from_slice(&bytes[body_start(&bytes)..]);
    let e = input_error(&lying);
    assert_eq!(e.element.name, "face");
    assert_eq!(e.element.index, Some(24));
}

#[test]
fn ascii_errors_give_the_line() {
    let ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
    let e = input_error(ply.as_bytes());
    assert_eq!(e.element.to_string(), "face 0");
    assert_eq!(e.position, Position::Line(13));
    let short = ply.replace("1 0 0\n", "1 0\n");
    let e = input_error(short.as_bytes());
    assert_eq!(e.position, Position::Line(11));
    assert_eq!(e.element.to_string(), "vertex 1");
}

#[test]
fn missing_pieces_are_named() {
    let no_z = "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
    let e = input_error(no_z.as_bytes());
    assert_eq!(e.element.name, "header");
    assert!(e.reason.contains("`z`"), "{}", e.reason);
    let e = input_error(b"");
    assert!(e.reason.contains("empty"));
    let e = input_error(&[0x17, 0xff, 0x00, 0x42, 0x99]);
    assert!(e.reason.contains("not a PLY"), "{}", e.reason);
    let e = input_error(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n");
    assert_eq!(e.element.to_string(), "face 0");
    assert_eq!(e.position, Position::Line(6));
}
