//! Wavefront OBJ input: `v` and `f` lines; everything else is ignored.
//!
//! A vertex is `v x y z` (a fourth coordinate `w` and per-vertex colors after it are
//! ignored). A face is `f c1 c2 c3 ...`, each corner `i`, `i/t`, `i//n` or `i/t/n`, where `i`
//! counts from 1, or from the end when negative (`-1` is the latest vertex so far). Polygons
//! are fanned into triangles like every other reader's. Lines of other kinds (`vn`, `vt`, `o`,
//! `g`, `s`, `usemtl`, `mtllib`, `l`, `p`, comments) are skipped without being decoded, so a
//! material name in a legacy encoding does not stop the read.

use std::path::Path;

use crate::error::{Element, Error, Position, Result};
use crate::mesh::{Mesh, VertexId};
use crate::storage::Store;

/// The largest positive corner index beyond the vertices read so far: (line, face, index).
type Forward = Option<(u64, u64, i64)>;

/// Reads an OBJ file from its bytes. `path` names the file in error messages.
pub fn parse(bytes: &[u8], path: &Path, store: &Store) -> Result<Mesh> {
    let mut mesh = Mesh::new_in(store);
    let mut corners: Vec<i64> = Vec::with_capacity(8);
    let mut resolved: Vec<VertexId> = Vec::with_capacity(8);
    // Faces may name vertices that come later in the file (positive indices); the largest
    // such index is checked once all vertices are known, with its line to blame.
    let mut forward: Forward = None;
    let mut faces = 0u64;
    for (line_no, line) in (1u64..).zip(bytes.split(|&b| b == b'\n')) {
        let line = line.split(|&b| b == b'#').next().unwrap_or(&[]);
        let mut tokens = line
            .split(|b| b.is_ascii_whitespace())
            .filter(|t| !t.is_empty());
        let Some(kind) = tokens.next() else { continue };
        let err = |element: Element, reason: String| {
            Error::input(path, element, Position::Line(line_no), reason)
        };
        match kind {
            b"v" => {
                let index = mesh.positions.len() as u64;
                let bad = |reason: String| err(Element::at("vertex", index), reason);
                let p = vertex(tokens, &bad)?;
                if mesh.positions.len() == u32::MAX as usize {
                    return Err(bad(
                        "more vertices than this build supports (4294967295)".into()
                    ));
                }
                mesh.positions.push(p);
            }
            b"f" => {
                let index = faces;
                faces += 1;
                let bad = |reason: String| err(Element::at("face", index), reason);
                face_corners(tokens, &mut corners, &bad)?;
                let known = mesh.positions.len() as i64;
                let at = (line_no, index);
                resolve(&corners, known, at, &mut forward, &mut resolved, &bad)?;
                mesh.push_polygon(&resolved);
                if mesh.triangles.len() > u32::MAX as usize {
                    return Err(bad(
                        "more triangles than this build supports (4294967295)".into()
                    ));
                }
            }
            _ => {}
        }
    }
    let n = mesh.positions.len() as i64;
    if let Some((line, face, c)) = forward.filter(|&(_, _, c)| c > n) {
        return Err(Error::input(
            path,
            Element::at("face", face),
            Position::Line(line),
            format!("corner index {c} is out of range (the file has {n} vertices)"),
        ));
    }
    if mesh.positions.is_empty() {
        return Err(Error::input(
            path,
            Element::named("vertex"),
            Position::Unknown,
            "the file has no `v` lines: not an OBJ mesh",
        ));
    }
    Ok(mesh)
}

/// The position of a `v` line from the tokens after `v` (any after the third are ignored).
fn vertex<'a>(
    mut tokens: impl Iterator<Item = &'a [u8]>,
    bad: &dyn Fn(String) -> Error,
) -> Result<[f64; 3]> {
    let mut p = [0.0; 3];
    for c in p.iter_mut() {
        let tok = tokens
            .next()
            .ok_or_else(|| bad("a vertex needs 3 coordinates".into()))?;
        *c = number(tok).ok_or_else(|| {
            bad(format!(
                "`{}` is not a number",
                String::from_utf8_lossy(tok)
            ))
        })?;
        if !c.is_finite() {
            return Err(bad(format!(
                "coordinate `{}` is not a finite number",
                String::from_utf8_lossy(tok)
            )));
        }
    }
    Ok(p)
}

/// The vertex indices of an `f` line's corners, as written, into `corners`.
fn face_corners<'a>(
    tokens: impl Iterator<Item = &'a [u8]>,
    corners: &mut Vec<i64>,
    bad: &dyn Fn(String) -> Error,
) -> Result<()> {
    corners.clear();
    for tok in tokens {
        let i = tok.split(|&b| b == b'/').next().unwrap_or(&[]);
        let v = std::str::from_utf8(i)
            .ok()
            .and_then(|s| s.parse::<i64>().ok())
            .ok_or_else(|| {
                bad(format!(
                    "corner `{}` does not start with a vertex index",
                    String::from_utf8_lossy(tok)
                ))
            })?;
        corners.push(v);
    }
    if corners.len() < 3 {
        return Err(bad(format!(
            "a face needs at least 3 corners, this one has {}",
            corners.len()
        )));
    }
    Ok(())
}

/// The corners as 0-based vertex ids into `resolved`, `known` vertices read so far: negative
/// indices count back from the latest; a positive one beyond `known` is recorded in
/// `forward` (with `at`, the line and the face) when it is the largest so far.
fn resolve(
    corners: &[i64],
    known: i64,
    at: (u64, u64),
    forward: &mut Forward,
    resolved: &mut Vec<VertexId>,
    bad: &dyn Fn(String) -> Error,
) -> Result<()> {
    resolved.clear();
    for &c in corners {
        let v = match c {
            0 => return Err(bad("corner index 0: OBJ indices start at 1".into())),
            c if c < 0 => {
                if -c > known {
                    return Err(bad(format!(
                        "relative corner index {c} reaches before the first vertex ({known} vertices so far)"
                    )));
                }
                known + c
            }
            c => {
                if c > u32::MAX as i64 {
                    return Err(bad(format!("corner index {c} is out of range")));
                }
                if c > known && forward.map_or(true, |(_, _, m)| c > m) {
                    *forward = Some((at.0, at.1, c));
                }
                c - 1
            }
        };
        resolved.push(v as VertexId);
    }
    Ok(())
}

fn number(tok: &[u8]) -> Option<f64> {
    std::str::from_utf8(tok).ok()?.parse::<f64>().ok()
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    proptest! {
        /// Faces written with every corner form (`i`, `i/t`, `i//n`, `i/t/n`, negative from
        /// the end), among lines of other kinds, read back as their vertices fanned.
        #[test]
        fn obj_reads_back_faces_in_every_corner_form(
            points in proptest::collection::vec(
                (-1000i32..1000, -1000i32..1000, -1000i32..1000), 3..15),
            faces in proptest::collection::vec(
                proptest::collection::vec((any::<prop::sample::Index>(), 0usize..5), 3..6),
                0..12),
        ) {
            let points: Vec<[f64; 3]> = points
                .iter()
                .map(|&(x, y, z)| [x as f64 / 8.0, y as f64 / 8.0, z as f64 / 8.0])
                .collect();
            let n = points.len();
            let mut text = String::from("# made by hand\nmtllib x.mtl\no thing\n");
            for p in &points {
                text += &format!("v {} {} {}\nvn 0 0 1\n", p[0], p[1], p[2]);
            }
            text += "vt 0.5 0.5\ng part\ns off\n";
            let mut expected: Vec<[u32; 3]> = Vec::new();
            for f in &faces {
                text += "f";
                let ids: Vec<u32> = f.iter().map(|(i, _)| i.index(n) as u32).collect();
                for (&id, &(_, form)) in ids.iter().zip(f) {
                    let one = id as i64 + 1;
                    text += &match form {
                        0 => format!(" {one}"),
                        1 => format!(" {one}/1"),
                        2 => format!(" {one}//1"),
                        3 => format!(" {one}/1/1"),
                        _ => format!(" {}", one - n as i64 - 1),
                    };
                }
                text += "\n";
                for k in 1..ids.len() - 1 {
                    expected.push([ids[0], ids[k], ids[k + 1]]);
                }
            }
            let mesh = parse(text.as_bytes(), "t.obj".as_ref(), &Store::in_memory()).unwrap();
            prop_assert_eq!(mesh.positions.to_vec(), points);
            prop_assert_eq!(mesh.triangles.to_vec(), expected);
            prop_assert_eq!(mesh.polygons, faces.len() as u64);
        }
    }

    #[test]
    fn a_corner_past_the_vertices_is_refused() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
        let err = parse(text.as_bytes(), "t.obj".as_ref(), &Store::in_memory()).unwrap_err();
        assert!(err.is_bad_input(), "{err}");
        let text = "v 0 0 0\nf -1 -2 -3\n";
        assert!(parse(text.as_bytes(), "t.obj".as_ref(), &Store::in_memory()).is_err());
    }
}
