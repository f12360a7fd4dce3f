//! STL input, binary and ASCII: a triangle soup whose corners are welded into vertices.
//!
//! STL stores every triangle with its own three corners, so a closed surface comes as
//! disconnected triangles. Corners at exactly the same position (bit for bit, after the
//! float-to-double conversion, with `-0` equal to `0`) become one vertex, numbered in the
//! order of first appearance; nothing is merged by tolerance, which would change the
//! topology of fine meshes. The reader says how many corners it welded ([`Welded`]).
//!
//! Binary STL: an 80-byte header, a little-endian `u32` triangle count, then 50 bytes per
//! triangle (normal, three corners as `f32` triples, a 2-byte attribute). The count must
//! match the file's size: a truncated file is an error at the byte where it ends. ASCII STL:
//! `solid`, then `facet normal ... outer loop vertex x y z (3x) endloop endfacet`, then
//! `endsolid`; several solids in one file are read as one mesh.

use std::collections::HashMap;
use std::path::Path;

use crate::error::{Element, Error, Position, Result};
use crate::mesh::{Mesh, VertexId};
use crate::storage::Store;

/// How many corners an STL read welded: `corners` (3 per triangle) became `vertices`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Welded {
    /// Triangle corners in the file.
    pub corners: u64,
    /// Distinct positions among them: the vertices of the mesh.
    pub vertices: u64,
}

/// True when `bytes` is laid out as a binary STL: its size is exactly what the triangle
/// count at byte 80 says. (A binary file may begin with `solid` too, so the text is not a
/// test.)
pub fn is_binary(bytes: &[u8]) -> bool {
    bytes.len() >= 84 && {
        let n = u32::from_le_bytes(bytes[80..84].try_into().expect("4 bytes")) as u64;
        bytes.len() as u64 == 84 + 50 * n
    }
}

/// True when `bytes` starts like an ASCII STL (`solid`, then a `facet` or `endsolid`).
pub fn is_ascii(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(4096)];
    let text = String::from_utf8_lossy(head);
    let mut words = text.split_ascii_whitespace();
    words.next() == Some("solid") && words.take(64).any(|w| w == "facet" || w == "endsolid")
}

/// Reads an STL file (binary or ASCII, by [`is_binary`]) from its bytes.
pub fn parse(bytes: &[u8], path: &Path, store: &Store) -> Result<(Mesh, Welded)> {
    if is_ascii(bytes) && !is_binary(bytes) {
        parse_ascii(bytes, path, store)
    } else {
        parse_binary(bytes, path, store)
    }
}

/// Welds corners by exact position, in order of first appearance.
struct Welder {
    mesh: Mesh,
    index: HashMap<[u64; 3], VertexId>,
    corners: u64,
}

impl Welder {
    fn new(store: &Store, triangles: usize) -> Self {
        let mut mesh = Mesh::new_in(store);
        mesh.triangles = store.with_capacity(triangles);
        Welder {
            mesh,
            index: HashMap::new(),
            corners: 0,
        }
    }

    fn vertex(&mut self, p: [f64; 3]) -> VertexId {
        self.corners += 1;
        let key = p.map(|c| if c == 0.0 { 0 } else { c.to_bits() });
        let next = self.mesh.positions.len() as VertexId;
        *self.index.entry(key).or_insert_with(|| {
            self.mesh.positions.push(p);
            next
        })
    }

    fn finish(self) -> (Mesh, Welded) {
        let welded = Welded {
            corners: self.corners,
            vertices: self.mesh.positions.len() as u64,
        };
        (self.mesh, welded)
    }
}

fn parse_binary(bytes: &[u8], path: &Path, store: &Store) -> Result<(Mesh, Welded)> {
    let err = |element: Element, at: u64, reason: String| {
        Error::input(path, element, Position::Byte(at), reason)
    };
    if bytes.len() < 84 {
        return Err(err(
            Element::named("header"),
            bytes.len() as u64,
            format!(
                "a binary STL starts with 84 bytes (header and triangle count); the file has {}",
                bytes.len()
            ),
        ));
    }
    let n = u32::from_le_bytes(bytes[80..84].try_into().expect("4 bytes")) as u64;
    if n > (u32::MAX / 3) as u64 {
        return Err(err(
            Element::named("header"),
            80,
            format!(
                "{n} triangles: more than this build supports ({})",
                u32::MAX / 3
            ),
        ));
    }
    let body = bytes.len() as u64 - 84;
    if body < 50 * n {
        let whole = body / 50;
        return Err(err(
            Element::at("triangle", whole),
            84 + 50 * whole,
            format!(
                "the file ends inside triangle {whole}: the header declares {n} triangles ({} bytes), the file has {} bytes",
                84 + 50 * n,
                bytes.len()
            ),
        ));
    }
    if body > 50 * n {
        return Err(err(
            Element::named("file"),
            84 + 50 * n,
            format!(
                "{} bytes after the {n} triangles the header declares (a wrong count, or not a binary STL)",
                body - 50 * n
            ),
        ));
    }
    let mut w = Welder::new(store, n as usize);
    for (t, rec) in bytes[84..].chunks_exact(50).enumerate() {
        let mut tri = [0; 3];
        for (k, v) in tri.iter_mut().enumerate() {
            let mut p = [0.0; 3];
            for (c, x) in p.iter_mut().enumerate() {
                let at = 12 + 12 * k + 4 * c;
                *x = f32::from_le_bytes(rec[at..at + 4].try_into().expect("4 bytes")) as f64;
            }
            if !p.iter().all(|c| c.is_finite()) {
                return Err(err(
                    Element::at("triangle", t as u64),
                    84 + 50 * t as u64 + 12 + 12 * k as u64,
                    format!("corner {k} is not a finite point: {p:?}"),
                ));
            }
            *v = w.vertex(p);
        }
        w.mesh.triangles.push(tri);
        w.mesh.polygons += 1;
    }
    Ok(w.finish())
}

fn parse_ascii(bytes: &[u8], path: &Path, store: &Store) -> Result<(Mesh, Welded)> {
    let mut w = Welder::new(store, 0);
    let mut corner: Vec<VertexId> = Vec::with_capacity(3);
    let mut facet: Option<(u64, u64)> = None;
    let mut triangle = 0u64;
    for (line_no, line) in (1u64..).zip(bytes.split(|&b| b == b'\n')) {
        let text = String::from_utf8_lossy(line);
        let mut tokens = text.split_ascii_whitespace();
        let Some(kind) = tokens.next() else { continue };
        let err = |reason: String| {
            Error::input(
                path,
                Element::at("triangle", triangle),
                Position::Line(line_no),
                reason,
            )
        };
        match kind {
            "facet" => {
                if facet.is_some() {
                    return Err(err("`facet` before the previous `endfacet`".into()));
                }
                facet = Some((line_no, triangle));
                corner.clear();
            }
            "vertex" => {
                if facet.is_none() {
                    return Err(err("`vertex` outside a `facet`".into()));
                }
                let mut p = [0.0; 3];
                for c in p.iter_mut() {
                    let tok = tokens
                        .next()
                        .ok_or_else(|| err("a vertex needs 3 coordinates".into()))?;
                    *c = tok
                        .parse::<f64>()
                        .map_err(|_| err(format!("`{tok}` is not a number")))?;
                    if !c.is_finite() {
                        return Err(err(format!("coordinate `{tok}` is not a finite number")));
                    }
                }
                if corner.len() == 3 {
                    return Err(err("a facet has more than 3 vertices".into()));
                }
                corner.push(w.vertex(p));
            }
            "endfacet" => {
                if corner.len() != 3 {
                    return Err(err(format!(
                        "a facet needs 3 vertices, this one has {}",
                        corner.len()
                    )));
                }
                if triangle >= (u32::MAX / 3) as u64 {
                    return Err(err(format!(
                        "more triangles than this build supports ({})",
                        u32::MAX / 3
                    )));
                }
                w.mesh.triangles.push([corner[0], corner[1], corner[2]]);
                w.mesh.polygons += 1;
                triangle += 1;
                facet = None;
            }
            "solid" | "endsolid" | "outer" | "endloop" => {}
            other => {
                return Err(err(format!(
                    "unexpected `{other}` in an ASCII STL (expected facet, outer loop, vertex, endloop, endfacet)"
                )))
            }
        }
    }
    if let Some((line, t)) = facet {
        return Err(Error::input(
            path,
            Element::at("triangle", t),
            Position::Line(line),
            "the file ends inside this facet",
        ));
    }
    Ok(w.finish())
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    fn binary(corners: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut b = vec![b' '; 80];
        b.extend_from_slice(&(corners.len() as u32).to_le_bytes());
        for t in corners {
            b.extend_from_slice(&[0u8; 12]);
            for c in t {
                for x in c {
                    b.extend_from_slice(&x.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0, 0]);
        }
        b
    }

    fn ascii(corners: &[[[f32; 3]; 3]]) -> String {
        let mut s = String::from("solid t\n");
        for t in corners {
            s += "facet normal 0 0 1\nouter loop\n";
            for c in t {
                s += &format!("vertex {} {} {}\n", c[0], c[1], c[2]);
            }
            s += "endloop\nendfacet\n";
        }
        s + "endsolid t\n"
    }

    proptest! {
        /// A soup over a few positions, binary and ASCII: the corners welded into vertices
        /// numbered by first appearance, as a naive pass over the corners numbers them.
        #[test]
        fn stl_welds_corners_in_order_of_first_appearance(
            corners in proptest::collection::vec(
                proptest::collection::vec((0u8..4, 0u8..3, 0u8..2), 3), 1..20),
        ) {
            let soup: Vec<[[f32; 3]; 3]> = corners
                .iter()
                .map(|t| {
                    let c = |k: usize| [t[k].0 as f32 * 0.5, t[k].1 as f32, t[k].2 as f32 + 0.25];
                    [c(0), c(1), c(2)]
                })
                .collect();
            let mut ids: Vec<[f32; 3]> = Vec::new();
            let mut expected: Vec<[u32; 3]> = Vec::new();
            for t in &soup {
                expected.push(t.map(|c| match ids.iter().position(|&p| p == c) {
                    Some(i) => i as u32,
                    None => {
                        ids.push(c);
                        ids.len() as u32 - 1
                    }
                }));
            }
            let points: Vec<[f64; 3]> = ids.iter().map(|p| p.map(f64::from)).collect();
            let store = Store::in_memory();
            let text = ascii(&soup);
            for bytes in [binary(&soup), text.into_bytes()] {
                let (mesh, welded) = parse(&bytes, "t.stl".as_ref(), &store).unwrap();
                prop_assert_eq!(welded.corners, 3 * soup.len() as u64);
                prop_assert_eq!(welded.vertices, ids.len() as u64);
                prop_assert_eq!(mesh.positions.to_vec(), points.clone());
                prop_assert_eq!(mesh.triangles.to_vec(), expected.clone());
            }
        }
    }

    #[test]
    fn a_binary_file_shorter_than_its_count_is_refused() {
        let mut b = binary(&[[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]; 2]);
        b.truncate(b.len() - 10);
        assert!(parse(&b, "t.stl".as_ref(), &Store::in_memory()).is_err());
    }
}
