//! OFF input, the format of the original ReebHanTun program.
//!
//! `OFF` (or `COFF`, `NOFF`, `CNOFF`, `STOFF`: the letters only announce extra per-vertex
//! values, which are ignored), then the counts `vertices faces edges`, then one vertex per
//! line (`x y z` and anything after), then one face per line (`n i1 ... in` and anything
//! after, such as a color). `#` starts a comment. Binary OFF is refused with a clear error.

use std::path::Path;

use crate::error::{Element, Error, Position, Result};
use crate::mesh::{Mesh, VertexId};
use crate::storage::Store;

/// Reads an OFF file from its bytes. `path` names the file in error messages.
pub fn parse(bytes: &[u8], path: &Path, store: &Store) -> Result<Mesh> {
    let mut lines = Lines::new(bytes, path);
    let (nv, nf) = header(&mut lines)?;
    // Each record takes at least a few bytes: never trust a count beyond what the file holds.
    let left = bytes.len() / 6;
    let mut mesh = Mesh {
        positions: store.with_capacity((nv as usize).min(left)),
        triangles: store.with_capacity((nf as usize).min(left)),
        polygons: 0,
    };
    for index in 0..nv {
        let p = vertex(&mut lines, index, nv)?;
        mesh.positions.push(p);
    }
    let mut corners: Vec<VertexId> = Vec::with_capacity(8);
    for index in 0..nf {
        face(&mut lines, index, nf, nv, &mut corners)?;
        mesh.push_polygon(&corners);
    }
    if mesh.triangles.len() > u32::MAX as usize {
        return Err(lines.err(
            Element::named("face"),
            Position::Unknown,
            "more triangles than this build supports (4294967295)",
        ));
    }
    Ok(mesh)
}

/// The vertex and face counts of the header at the start of `bytes`, or `None` when it is not
/// an OFF header (for a budget check before the file is read).
pub fn header_counts(bytes: &[u8], path: &Path) -> Option<(u64, u64)> {
    header(&mut Lines::new(bytes, path)).ok()
}

/// Reads the header, the magic word and the counts (on its line or the next), and returns the
/// vertex and face counts (the edge count, if any, is not needed and not read). The counts
/// come first so that the records after them can be read, and checked, one at a time.
fn header(lines: &mut Lines) -> Result<(u64, u64)> {
    let (line_no, first) = lines.next_tokens()?.ok_or_else(|| {
        lines.err(
            Element::named("header"),
            Position::Unknown,
            "the file is empty",
        )
    })?;
    let mut tokens = first.into_iter();
    let magic = tokens.next().unwrap_or_default();
    let plain = magic
        .trim_start_matches("ST")
        .trim_start_matches('C')
        .trim_start_matches('N');
    if plain != "OFF" {
        return Err(lines.err(
            Element::named("header"),
            Position::Line(line_no),
            format!("expected `OFF`, found `{magic}`"),
        ));
    }
    let mut rest: Vec<&str> = tokens.collect();
    if rest
        .first()
        .is_some_and(|t| t.eq_ignore_ascii_case("binary"))
    {
        return Err(lines.err(
            Element::named("header"),
            Position::Line(line_no),
            "binary OFF is not supported; convert it to PLY",
        ));
    }
    let mut counts_line = line_no;
    if rest.is_empty() {
        let (l, t) = lines.next_tokens()?.ok_or_else(|| {
            lines.err(
                Element::named("header"),
                Position::Unknown,
                "the vertex and face counts are missing",
            )
        })?;
        counts_line = l;
        rest = t;
    }
    let count = |k: usize, what: &str| -> Result<u64> {
        let t = rest.get(k).ok_or_else(|| {
            lines.err(
                Element::named("header"),
                Position::Line(counts_line),
                format!("the {what} count is missing"),
            )
        })?;
        t.parse::<u64>().map_err(|_| {
            lines.err(
                Element::named("header"),
                Position::Line(counts_line),
                format!("the {what} count `{t}` is not a non-negative integer"),
            )
        })
    };
    let nv = count(0, "vertex")?;
    let nf = count(1, "face")?;
    if nv > u32::MAX as u64 {
        return Err(lines.err(
            Element::named("header"),
            Position::Line(counts_line),
            format!("{nv} vertices: more than this build supports (4294967295)"),
        ));
    }
    Ok((nv, nf))
}

/// Reads vertex `index` of the `nv` the header declares: its first three tokens, each a finite
/// number; the rest of the line (colours, normals) is ignored. One record per call, so that an
/// error names the vertex and its line.
fn vertex(lines: &mut Lines, index: u64, nv: u64) -> Result<[f64; 3]> {
    let (l, t) = lines.next_tokens()?.ok_or_else(|| {
        lines.err(
            Element::at("vertex", index),
            Position::Unknown,
            format!("the file ends before vertex {index} (the header declares {nv})"),
        )
    })?;
    let bad = |reason: String| lines.err(Element::at("vertex", index), Position::Line(l), reason);
    if t.len() < 3 {
        return Err(bad(format!(
            "a vertex needs 3 coordinates, found {}",
            t.len()
        )));
    }
    let mut p = [0.0; 3];
    for (c, tok) in p.iter_mut().zip(&t) {
        *c = tok
            .parse::<f64>()
            .map_err(|_| bad(format!("`{tok}` is not a number")))?;
        if !c.is_finite() {
            return Err(bad(format!("coordinate `{tok}` is not a finite number")));
        }
    }
    Ok(p)
}

/// Reads face `index` of the `nf` the header declares into `corners`: its corner count, then
/// that many vertex ids, each below `nv`; anything after them (a colour) is ignored. The
/// buffer is the caller's so that a file of millions of faces allocates it once.
fn face(
    lines: &mut Lines,
    index: u64,
    nf: u64,
    nv: u64,
    corners: &mut Vec<VertexId>,
) -> Result<()> {
    let (l, t) = lines.next_tokens()?.ok_or_else(|| {
        lines.err(
            Element::at("face", index),
            Position::Unknown,
            format!("the file ends before face {index} (the header declares {nf})"),
        )
    })?;
    let bad = |reason: String| lines.err(Element::at("face", index), Position::Line(l), reason);
    let n: i64 = t[0]
        .parse()
        .map_err(|_| bad(format!("the corner count `{}` is not an integer", t[0])))?;
    if n < 3 {
        return Err(bad(format!(
            "a face needs at least 3 corners, this one has {n}"
        )));
    }
    if t.len() < 1 + n as usize {
        return Err(bad(format!(
            "the face declares {n} corners but lists {}",
            t.len() - 1
        )));
    }
    corners.clear();
    for tok in &t[1..=n as usize] {
        let v: i64 = tok
            .parse()
            .map_err(|_| bad(format!("corner `{tok}` is not an integer")))?;
        if v < 0 || v as u64 >= nv {
            return Err(bad(format!(
                "corner index {v} is out of range (the file has {nv} vertices)"
            )));
        }
        corners.push(v as VertexId);
    }
    Ok(())
}

/// Non-empty, comment-stripped lines with their 1-based numbers.
struct Lines<'a> {
    rest: &'a [u8],
    line: u64,
    path: &'a Path,
}

impl<'a> Lines<'a> {
    fn new(bytes: &'a [u8], path: &'a Path) -> Self {
        Lines {
            rest: bytes,
            line: 0,
            path,
        }
    }

    fn err(&self, element: Element, position: Position, reason: impl Into<String>) -> Error {
        Error::input(self.path, element, position, reason)
    }

    /// The next line that has tokens, or `None` at the end of the file.
    fn next_tokens(&mut self) -> Result<Option<(u64, Vec<&'a str>)>> {
        while !self.rest.is_empty() {
            self.line += 1;
            let end = memchr_newline(self.rest);
            let raw = &self.rest[..end];
            self.rest = &self.rest[(end + 1).min(self.rest.len())..];
            let text = std::str::from_utf8(raw).map_err(|_| {
                self.err(
                    Element::named("line"),
                    Position::Line(self.line),
                    "the line is not text (is this a binary file?)",
                )
            })?;
            let text = text.split('#').next().unwrap_or("");
            let tokens: Vec<&str> = text.split_ascii_whitespace().collect();
            if !tokens.is_empty() {
                return Ok(Some((self.line, tokens)));
            }
        }
        Ok(None)
    }
}

fn memchr_newline(b: &[u8]) -> usize {
    b.iter().position(|&c| c == b'\n').unwrap_or(b.len())
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    /// The OFF text of a mesh, written by hand here: the format as the module docs give it.
    fn write_off(points: &[[f64; 3]], faces: &[Vec<u32>]) -> String {
        let mut s = format!("OFF\n# a comment\n{} {} 0\n", points.len(), faces.len());
        for p in points {
            s += &format!("{} {} {}\n", p[0], p[1], p[2]);
        }
        for f in faces {
            s += &f.len().to_string();
            for v in f {
                s += &format!(" {v}");
            }
            s += "\n";
        }
        s
    }

    proptest! {
        /// Any mesh written as OFF reads back as its points and its polygons fanned from
        /// their first corners.
        #[test]
        fn off_reads_back_what_was_written(
            points in proptest::collection::vec(
                (-1000i32..1000, -1000i32..1000, -1000i32..1000), 3..20),
            faces in proptest::collection::vec(
                proptest::collection::vec(any::<prop::sample::Index>(), 3..7), 0..20),
        ) {
            // Quarters: exact in decimal, so the text round trip is exact.
            let points: Vec<[f64; 3]> = points
                .iter()
                .map(|&(x, y, z)| [x as f64 / 4.0, y as f64 / 4.0, z as f64 / 4.0])
                .collect();
            let faces: Vec<Vec<u32>> = faces
                .iter()
                .map(|f| f.iter().map(|i| i.index(points.len()) as u32).collect())
                .collect();
            let text = write_off(&points, &faces);
            let mesh = parse(text.as_bytes(), "t.off".as_ref(), &Store::in_memory()).unwrap();
            prop_assert_eq!(mesh.positions.to_vec(), points);
            prop_assert_eq!(mesh.polygons, faces.len() as u64);
            let fans: Vec<[u32; 3]> = faces
                .iter()
                .flat_map(|f| (1..f.len() - 1).map(move |k| [f[0], f[k], f[k + 1]]))
                .collect();
            prop_assert_eq!(mesh.triangles.to_vec(), fans);
        }
    }

    #[test]
    fn a_face_past_the_vertices_is_refused() {
        let text = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n";
        let err = parse(text.as_bytes(), "t.off".as_ref(), &Store::in_memory()).unwrap_err();
        assert!(err.to_string().contains("face"), "{err}");
    }
}
