//! Helpers shared by the integration tests: where the shared meshes are, the CLI, and
//! PLY files written by ply-rs (an encoder independent of the decoder under test).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use ply_rs::ply::{
    Addable, DefaultElement, ElementDef, Encoding, Ply, Property, PropertyDef, PropertyType,
    ScalarType,
};
use ply_rs::writer::Writer;

/// The folder of shared real meshes (`../shared/meshes`, or `$HANTUN_SHARED_MESHES`).
///
/// # Panics
/// When the folder is absent: a test that needs the real meshes fails with a message saying
/// where they were looked for, rather than pass without checking anything (`.ci/run` checks
/// for the folder before the tests).
pub fn shared_meshes() -> PathBuf {
    let dir = std::env::var_os("HANTUN_SHARED_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/meshes"));
    assert!(
        dir.join("MANIFEST.md").is_file(),
        "this test needs the shared meshes, and {} has no MANIFEST.md: put the shared meshes \
         folder at ../shared/meshes beside the checkout, or set HANTUN_SHARED_MESHES to it",
        dir.display()
    );
    dir
}

/// Runs the `hantun` binary with `args`, feeding `stdin` when given.
pub fn hantun(args: &[&str], stdin: Option<&[u8]>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_hantun"));
    cmd.args(args)
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("the hantun binary runs");
    if let Some(bytes) = stdin {
        use std::io::Write;
        let mut pipe = child.stdin.take().unwrap();
        pipe.write_all(bytes).unwrap();
    }
    child.wait_with_output().unwrap()
}

/// A small closed quad mesh, a 6 x 4 torus grid, built here without the library: positions
/// on a 1/8 grid (exact in float and double) and quads (to exercise fan triangulation).
pub fn quad_torus() -> (Vec<[f64; 3]>, Vec<Vec<u32>>) {
    let (nu, nv) = (6u32, 4u32);
    let mut positions = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let a = i as f64 / nu as f64 * std::f64::consts::TAU;
            let b = j as f64 / nv as f64 * std::f64::consts::TAU;
            let r = 3.0 + b.cos();
            let q = |x: f64| (x * 8.0).round() / 8.0;
            positions.push([q(r * a.cos()), q(r * a.sin()), q(b.sin())]);
        }
    }
    let id = |i: u32, j: u32| (i % nu) * nv + (j % nv);
    let mut faces = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            faces.push(vec![id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (positions, faces)
}

/// How to lay out a PLY file in [`write_ply`].
pub struct PlyLayout {
    pub encoding: Encoding,
    pub coord: ScalarType,
    pub count: ScalarType,
    pub index: ScalarType,
    /// Name of the corner list (`vertex_indices` or `vertex_index`).
    pub list_name: &'static str,
    /// Add other vertex properties around x, y, z, another face property and an extra
    /// element, as real files have.
    pub extras: bool,
}

fn scalar(t: &ScalarType, v: f64) -> Property {
    match t {
        ScalarType::Float => Property::Float(v as f32),
        ScalarType::Double => Property::Double(v),
        ScalarType::UChar => Property::UChar(v as u8),
        ScalarType::Int => Property::Int(v as i32),
        _ => unimplemented!("not used by the tests"),
    }
}

fn list(t: &ScalarType, v: &[u32]) -> Property {
    match t {
        ScalarType::Int => Property::ListInt(v.iter().map(|&x| x as i32).collect()),
        ScalarType::UInt => Property::ListUInt(v.to_vec()),
        ScalarType::UShort => Property::ListUShort(v.iter().map(|&x| x as u16).collect()),
        _ => unimplemented!("not used by the tests"),
    }
}

/// Writes `positions` and `faces` as a PLY file with ply-rs.
pub fn write_ply(positions: &[[f64; 3]], faces: &[Vec<u32>], layout: &PlyLayout) -> Vec<u8> {
    let mut ply = Ply::<DefaultElement>::new();
    ply.header.encoding = layout.encoding;
    let prop = |name: &str, t: PropertyType| PropertyDef::new(name.to_string(), t);
    let sc = |t: &ScalarType| PropertyType::Scalar(t.clone());
    if layout.extras {
        let mut material = ElementDef::new("material".to_string());
        material
            .properties
            .add(prop("shininess", sc(&ScalarType::Float)));
        ply.header.elements.add(material);
        let mut m = DefaultElement::new();
        m.insert("shininess".into(), Property::Float(0.5));
        ply.payload.insert("material".into(), vec![m.clone(), m]);
    }
    let mut vertex = ElementDef::new("vertex".to_string());
    if layout.extras {
        vertex
            .properties
            .add(prop("confidence", sc(&ScalarType::Float)));
        vertex.properties.add(prop("red", sc(&ScalarType::UChar)));
    }
    // z first: properties may come in any order.
    vertex.properties.add(prop("z", sc(&layout.coord)));
    vertex.properties.add(prop("x", sc(&layout.coord)));
    if layout.extras {
        vertex.properties.add(prop("nx", sc(&ScalarType::Double)));
    }
    vertex.properties.add(prop("y", sc(&layout.coord)));
    ply.header.elements.add(vertex);
    let mut face = ElementDef::new("face".to_string());
    if layout.extras {
        face.properties.add(prop("flags", sc(&ScalarType::Int)));
    }
    face.properties.add(prop(
        layout.list_name,
        PropertyType::List(layout.count.clone(), layout.index.clone()),
    ));
    if layout.extras {
        face.properties.add(prop(
            "texcoord",
            PropertyType::List(ScalarType::UChar, ScalarType::Float),
        ));
    }
    ply.header.elements.add(face);
    let vertices = positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut e = DefaultElement::new();
            if layout.extras {
                e.insert("confidence".into(), Property::Float(0.25));
                e.insert("red".into(), Property::UChar((i % 256) as u8));
                e.insert("nx".into(), Property::Double(-1.5));
            }
            e.insert("z".into(), scalar(&layout.coord, p[2]));
            e.insert("x".into(), scalar(&layout.coord, p[0]));
            e.insert("y".into(), scalar(&layout.coord, p[1]));
            e
        })
        .collect();
    ply.payload.insert("vertex".into(), vertices);
    let face_records = faces
        .iter()
        .map(|f| {
            let mut e = DefaultElement::new();
            if layout.extras {
                e.insert("flags".into(), Property::Int(-7));
                e.insert(
                    "texcoord".into(),
                    Property::ListFloat(vec![0.0; 2 * f.len()]),
                );
            }
            e.insert(layout.list_name.into(), list(&layout.index, f));
            e
        })
        .collect();
    ply.payload.insert("face".into(), face_records);
    let mut buf = Vec::new();
    Writer::new()
        .write_ply(&mut buf, &mut ply)
        .expect("ply-rs writes the test file");
    buf
}

/// Fan triangulation as the PLY/OFF convention means it, computed here independently.
pub fn fan(faces: &[Vec<u32>]) -> Vec<[u32; 3]> {
    faces
        .iter()
        .flat_map(|f| (1..f.len() - 1).map(move |k| [f[0], f[k], f[k + 1]]))
        .collect()
}

/// The quad torus as a plain binary little-endian PLY (float coordinates, uchar/int faces).
pub fn torus_ply_le() -> Vec<u8> {
    let (positions, faces) = quad_torus();
    let layout = PlyLayout {
        encoding: Encoding::BinaryLittleEndian,
        coord: ScalarType::Float,
        count: ScalarType::UChar,
        index: ScalarType::Int,
        list_name: "vertex_indices",
        extras: false,
    };
    write_ply(&positions, &faces, &layout)
}
