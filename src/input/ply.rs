//! PLY input: ASCII, binary little-endian and binary big-endian.
//!
//! The header is parsed by `ply-rs` (its maintained fork `ply-rs-bw`), and so are ASCII
//! bodies. Binary bodies are decoded here, straight from the memory-mapped bytes: `ply-rs`
//! builds a map per element, which was measured at 3.3 s and 2.6 GB for a 4M-triangle file
//! against 0.06 s for a direct decode, and huge scans are this tool's purpose.
//!
//! Vertices need scalar `x`, `y`, `z` (any numeric type; float or double in practice) and may
//! have any other properties in any order. Faces need a list property named
//! `vertex_indices` or `vertex_index` with an integer count and integer indices. Other
//! elements are skipped. Every count in the header is checked against the bytes that follow
//! before anything is allocated from it.

use std::io::Cursor;

use rayon::prelude::*;
use std::path::Path;

use ply_rs::parser::{Parser, Reader};
use ply_rs::ply::{
    ElementDef, Encoding, Header, Property, PropertyAccess, PropertyAccessResult, PropertyType,
    ScalarType,
};

use crate::error::{Element, Error, Position, Result};
use crate::mesh::{CompactMesh, Mesh, Positions, VertexId};
use crate::storage::{Array, Store};

/// Bodies at least this large are decoded by all threads (rayon keeps the order).
const PARALLEL_BYTES: usize = 1 << 20;

/// Decodes `body` as fixed records of `stride` bytes into a vector, in parallel for large
/// bodies (each thread fills its own slice of the preallocated output, so the order is the
/// file's). `None` when any record fails to decode.
fn decode_strided<T, F>(store: &Store, body: &[u8], stride: usize, decode: F) -> Option<Array<T>>
where
    T: bytemuck::Pod + Send,
    F: Fn(&[u8]) -> Option<T> + Sync,
{
    let n = body.len() / stride;
    let mut out = store.zeroed::<T>(n);
    const RECORDS: usize = 1 << 14;
    let ok = std::sync::atomic::AtomicBool::new(true);
    let fill = |(dst, src): (&mut [T], &[u8])| {
        for (d, r) in dst.iter_mut().zip(src.chunks_exact(stride)) {
            match decode(r) {
                Some(v) => *d = v,
                None => {
                    ok.store(false, std::sync::atomic::Ordering::Relaxed);
                    return;
                }
            }
        }
    };
    if body.len() >= PARALLEL_BYTES {
        out.par_chunks_mut(RECORDS)
            .zip(body.par_chunks(RECORDS * stride))
            .for_each(fill);
    } else {
        out.chunks_mut(RECORDS)
            .zip(body.chunks(RECORDS * stride))
            .for_each(fill);
    }
    ok.into_inner().then_some(out)
}

/// ply-rs's parse errors span several lines (`Line 4: Couldn't parse line.`, the line's
/// text, the grammar's expectations); a pipeline's log wants one line that says what was
/// read and where. The position (line) is reported separately.
fn one_line_reason(raw: &str) -> String {
    let first = raw.lines().next().unwrap_or(raw);
    let first = match first.split_once(": ") {
        Some((head, rest)) if head.starts_with("Line ") => rest,
        _ => first,
    };
    let text = raw
        .split("String: '")
        .nth(1)
        .and_then(|t| t.split('\'').next())
        .map(|t| t.trim_end_matches(['\r', '\n']));
    let column = raw
        .rsplit("column: ")
        .next()
        .filter(|_| raw.contains("column: "))
        .and_then(|t| t.split(|c: char| !c.is_ascii_digit()).next())
        .map(str::to_string)
        .or_else(|| {
            raw.rsplit("error at ")
                .next()
                .filter(|_| raw.contains("error at "))
                .and_then(|t| t.split(':').nth(1))
                .map(str::to_string)
        });
    match text {
        Some(t) if t.trim_start().starts_with("property") => format!(
            "unsupported or malformed property declaration `{t}` (types: char, uchar, short, ushort, int, uint, float, double, or int8 to float64)"
        ),
        Some(t) if first.contains("element line") => {
            let at = column.map_or(String::new(), |c| format!(" at column {c}"));
            format!("cannot read the record `{t}`: not a number{at} (values must be finite numbers of the declared types)")
        }
        Some(t) => {
            let at = column.map_or(String::new(), |c| format!(" at column {c}"));
            format!("{} `{t}`: not valid{at}", first.trim_end_matches('.'))
        }
        None => first.replace("Unexpected end of file", "the file ends"),
    }
}

/// Names under which files store the face corner list.
const FACE_LIST_NAMES: [&str; 2] = ["vertex_indices", "vertex_index"];

/// The counts of the `vertex` and `face` elements in the header at the start of `bytes` (0
/// for an element it lacks), or `None` when it is not a PLY header (for a budget check
/// before the file is read).
pub fn header_counts(bytes: &[u8]) -> Option<(u64, u64)> {
    let header = Parser::<AsciiRecord>::new()
        .read_header(&mut Reader::new(Cursor::new(bytes)))
        .ok()?;
    let count = |name: &str| header.elements.get(name).map_or(0, |e| e.count as u64);
    Some((count("vertex"), count("face")))
}

/// Reads a PLY file from its bytes. `path` names the file in error messages.
pub fn parse(bytes: &[u8], path: &Path, store: &Store) -> Result<Mesh> {
    parse_as(bytes, path, store, false).map(CompactMesh::into_mesh)
}

/// [`parse`] with the positions of binary `float` records decoded straight into single
/// precision (the others in double, as [`parse`] does).
pub fn parse_compact(bytes: &[u8], path: &Path, store: &Store) -> Result<CompactMesh> {
    parse_as(bytes, path, store, true)
}

pub(crate) fn parse_as(
    bytes: &[u8],
    path: &Path,
    store: &Store,
    narrow: bool,
) -> Result<CompactMesh> {
    let mut reader = Reader::new(Cursor::new(bytes));
    let parser = Parser::<AsciiRecord>::new();
    let header = parser.read_header(&mut reader).map_err(|e| {
        Error::input(
            path,
            Element::named("header"),
            e.line()
                .map_or(Position::Unknown, |l| Position::Line(l as u64)),
            one_line_reason(&e.to_string()),
        )
    })?;
    let body = reader.get_ref().position() as usize;
    let header_lines = bytes[..body].iter().filter(|&&b| b == b'\n').count() as u64;
    let layout = Layout::new(&header, path)?;
    match header.encoding {
        Encoding::Ascii => read_ascii(
            &parser,
            &mut reader,
            &header,
            &layout,
            header_lines,
            path,
            store,
        )
        .map(CompactMesh::from_double),
        Encoding::BinaryLittleEndian => {
            Binary::<Le>::new(bytes, body, &layout, path, store, narrow).read()
        }
        Encoding::BinaryBigEndian => {
            Binary::<Be>::new(bytes, body, &layout, path, store, narrow).read()
        }
    }
}

/// What the decoder needs to know about the elements, checked once from the header.
struct Layout {
    /// Index (in file order) of the `vertex` element.
    vertex: usize,
    /// Index (in file order) of the `face` element, when the file has one.
    face: Option<usize>,
    /// Per element: its name, count and property types in file order.
    elements: Vec<ElementLayout>,
    /// Position of `x`, `y`, `z` among the vertex element's properties.
    xyz: [usize; 3],
    /// Position of the corner list among the face element's properties.
    corners: usize,
}

struct ElementLayout {
    name: String,
    count: u64,
    props: Vec<PropertyType>,
}

impl Layout {
    fn new(header: &Header, path: &Path) -> Result<Layout> {
        let header_err = |reason: String| {
            Error::input(path, Element::named("header"), Position::Unknown, reason)
        };
        let elements: Vec<ElementLayout> = header
            .elements
            .values()
            .map(|e: &ElementDef| ElementLayout {
                name: e.name.clone(),
                count: e.count as u64,
                props: e.properties.values().map(|p| p.data_type.clone()).collect(),
            })
            .collect();
        let find = |name: &str| header.elements.get_index_of(name);
        let vertex = find("vertex").ok_or_else(|| header_err("no `vertex` element".into()))?;
        let vdef = &header.elements[vertex];
        let mut xyz = [0; 3];
        for (slot, axis) in xyz.iter_mut().zip(["x", "y", "z"]) {
            let i = vdef.properties.get_index_of(axis).ok_or_else(|| {
                header_err(format!("the `vertex` element has no `{axis}` property"))
            })?;
            if !matches!(vdef.properties[i].data_type, PropertyType::Scalar(_)) {
                return Err(header_err(format!(
                    "vertex property `{axis}` is a list; a number is needed"
                )));
            }
            *slot = i;
        }
        let face = find("face");
        let mut corners = 0;
        if let Some(f) = face {
            let fdef = &header.elements[f];
            let i = FACE_LIST_NAMES
                .iter()
                .find_map(|n| fdef.properties.get_index_of(*n))
                .ok_or_else(|| {
                    header_err(
                        "the `face` element has no `vertex_indices` or `vertex_index` list".into(),
                    )
                })?;
            match &fdef.properties[i].data_type {
                PropertyType::List(count, index) => {
                    for (what, ty) in [("count", count), ("index", index)] {
                        if matches!(ty, ScalarType::Float | ScalarType::Double) {
                            return Err(header_err(format!(
                                "face list `{}` has a floating-point {what} type; an integer type is needed",
                                fdef.properties[i].name
                            )));
                        }
                    }
                }
                PropertyType::Scalar(_) => {
                    return Err(header_err(format!(
                        "face property `{}` is a number; a list is needed",
                        fdef.properties[i].name
                    )))
                }
            }
            corners = i;
        }
        Ok(Layout {
            vertex,
            face,
            elements,
            xyz,
            corners,
        })
    }
}

fn scalar_size(t: &ScalarType) -> usize {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// Checks a decoded vertex count or corner index against the `u32` index width.
fn checked_u32(n: u64, what: &str, path: &Path) -> Result<u32> {
    u32::try_from(n).map_err(|_| {
        Error::input(
            path,
            Element::named("header"),
            Position::Unknown,
            format!("{n} {what}: more than this build supports (4294967295)"),
        )
    })
}

// ---------------------------------------------------------------------------------------------
// Binary bodies
// ---------------------------------------------------------------------------------------------

/// Byte order of a binary body; monomorphized so that the inner loops have no branch on it.
trait Endian {
    fn u16(b: [u8; 2]) -> u16;
    fn u32(b: [u8; 4]) -> u32;
    fn u64(b: [u8; 8]) -> u64;
}
struct Le;
struct Be;
impl Endian for Le {
    fn u16(b: [u8; 2]) -> u16 {
        u16::from_le_bytes(b)
    }
    fn u32(b: [u8; 4]) -> u32 {
        u32::from_le_bytes(b)
    }
    fn u64(b: [u8; 8]) -> u64 {
        u64::from_le_bytes(b)
    }
}
impl Endian for Be {
    fn u16(b: [u8; 2]) -> u16 {
        u16::from_be_bytes(b)
    }
    fn u32(b: [u8; 4]) -> u32 {
        u32::from_be_bytes(b)
    }
    fn u64(b: [u8; 8]) -> u64 {
        u64::from_be_bytes(b)
    }
}

/// Reads a scalar of type `t` at the start of `b` (which holds at least its size) as a float.
#[inline(always)]
fn read_real<E: Endian>(t: &ScalarType, b: &[u8]) -> f64 {
    match t {
        ScalarType::Float => f32::from_bits(E::u32(b[..4].try_into().unwrap())) as f64,
        ScalarType::Double => f64::from_bits(E::u64(b[..8].try_into().unwrap())),
        _ => read_int::<E>(t, b) as f64,
    }
}

/// Reads an integer scalar of type `t` at the start of `b` (which holds at least its size).
#[inline(always)]
fn read_int<E: Endian>(t: &ScalarType, b: &[u8]) -> i64 {
    match t {
        ScalarType::Char => b[0] as i8 as i64,
        ScalarType::UChar => b[0] as i64,
        ScalarType::Short => E::u16(b[..2].try_into().unwrap()) as i16 as i64,
        ScalarType::UShort => E::u16(b[..2].try_into().unwrap()) as i64,
        ScalarType::Int => E::u32(b[..4].try_into().unwrap()) as i32 as i64,
        ScalarType::UInt => E::u32(b[..4].try_into().unwrap()) as i64,
        // The layout check refuses float counts and indices; a float elsewhere is only
        // skipped, never read as an integer.
        ScalarType::Float | ScalarType::Double => read_real::<E>(t, b) as i64,
    }
}

struct Binary<'a, E> {
    bytes: &'a [u8],
    pos: usize,
    layout: &'a Layout,
    path: &'a Path,
    store: &'a Store,
    /// Whether `float` coordinates are kept in single precision.
    narrow: bool,
    _endian: std::marker::PhantomData<E>,
}

impl<'a, E: Endian> Binary<'a, E> {
    fn new(
        bytes: &'a [u8],
        body: usize,
        layout: &'a Layout,
        path: &'a Path,
        store: &'a Store,
        narrow: bool,
    ) -> Self {
        Binary {
            bytes,
            pos: body,
            layout,
            path,
            store,
            narrow,
            _endian: std::marker::PhantomData,
        }
    }

    fn err(&self, element: &str, index: u64, at: usize, reason: impl Into<String>) -> Error {
        Error::input(
            self.path,
            Element::at(element, index),
            Position::Byte(at as u64),
            reason,
        )
    }

    /// The error for a record that runs past the end of the file.
    fn truncated(&self, el: &ElementLayout, index: u64, at: usize) -> Error {
        self.err(
            &el.name,
            index,
            at,
            format!(
                "the file ends inside this record (the header declares {} `{}` records; the file has {} bytes)",
                el.count,
                el.name,
                self.bytes.len()
            ),
        )
    }

    fn read(mut self) -> Result<CompactMesh> {
        // The faces go into a mesh of no positions: those are kept apart, in their precision.
        let mut mesh = Mesh::new_in(self.store);
        let mut positions = Positions::Double(self.store.with_capacity(0));
        let layout = self.layout;
        for (i, el) in layout.elements.iter().enumerate() {
            if i == layout.vertex {
                positions = self.vertices(el)?;
            } else if Some(i) == layout.face {
                self.faces(el, &mut mesh)?;
            } else {
                self.skip(el)?;
            }
        }
        Ok(CompactMesh {
            positions,
            triangles: mesh.triangles,
            polygons: mesh.polygons,
        })
    }

    /// The fixed record size of an element whose properties are all scalars.
    fn stride(el: &ElementLayout) -> Option<usize> {
        el.props
            .iter()
            .map(|p| match p {
                PropertyType::Scalar(t) => Some(scalar_size(t)),
                PropertyType::List(..) => None,
            })
            .sum()
    }

    /// Checks that `count` fixed records of `stride` bytes fit in what is left of the file.
    fn fixed_span(&self, el: &ElementLayout, stride: usize) -> Result<usize> {
        let left = self.bytes.len() - self.pos;
        match (el.count as usize).checked_mul(stride) {
            Some(n) if n <= left && el.count <= usize::MAX as u64 => Ok(n),
            _ => {
                let index = (left / stride.max(1)) as u64;
                Err(self.truncated(el, index, self.pos + index as usize * stride))
            }
        }
    }

    fn vertices(&mut self, el: &ElementLayout) -> Result<Positions> {
        checked_u32(el.count, "vertices", self.path)?;
        let [ix, iy, iz] = self.layout.xyz;
        let ty = |i: usize| match &el.props[i] {
            PropertyType::Scalar(t) => t.clone(),
            PropertyType::List(..) => unreachable!("the layout check refuses list coordinates"),
        };
        let (tx, ty_, tz) = (ty(ix), ty(iy), ty(iz));
        let start = self.pos;
        let positions = if let Some(stride) = Self::stride(el) {
            // Fixed-size records: every coordinate is at a known offset, so the body is read
            // as a strided array with a single bounds check up front.
            let span = self.fixed_span(el, stride)?;
            let offset = |i: usize| -> usize {
                el.props[..i]
                    .iter()
                    .map(|p| match p {
                        PropertyType::Scalar(t) => scalar_size(t),
                        PropertyType::List(..) => 0,
                    })
                    .sum()
            };
            let (ox, oy, oz) = (offset(ix), offset(iy), offset(iz));
            let body = &self.bytes[start..start + span];
            let floats = [&tx, &ty_, &tz].iter().all(|t| **t == ScalarType::Float);
            let checked: Option<Positions> = if stride == 0 {
                Some(Positions::Double(self.store.with_capacity(0)))
            } else if floats {
                // The layout of scans (three `float`s): decoded without a per-value type
                // dispatch, each record checked as it is read, which spares a pass over the
                // decoded array. `None` sends a file with a coordinate that is not finite to
                // the general loop below, which names it.
                let c =
                    |r: &[u8], o: usize| f32::from_bits(E::u32(r[o..o + 4].try_into().unwrap()));
                let decode = |r: &[u8]| {
                    let p = [c(r, ox), c(r, oy), c(r, oz)];
                    p.iter().all(|x| x.is_finite()).then_some(p)
                };
                if self.narrow {
                    decode_strided(self.store, body, stride, decode).map(Positions::Single)
                } else {
                    decode_strided(self.store, body, stride, |r| {
                        decode(r).map(|p| p.map(f64::from))
                    })
                    .map(Positions::Double)
                }
            } else {
                None
            };
            if let Some(positions) = checked {
                self.pos += span;
                return Ok(positions);
            }
            let decode = |r: &[u8]| {
                Some([
                    read_real::<E>(&tx, &r[ox..]),
                    read_real::<E>(&ty_, &r[oy..]),
                    read_real::<E>(&tz, &r[oz..]),
                ])
            };
            let positions = decode_strided(self.store, body, stride, decode)
                .expect("vertex records always decode");
            self.pos += span;
            if let Some(i) = positions
                .iter()
                .position(|p| !p.iter().all(|c| c.is_finite()))
            {
                return Err(self.err(
                    "vertex",
                    i as u64,
                    start + i * stride,
                    format!("coordinate is not a finite number: {:?}", positions[i]),
                ));
            }
            Positions::Double(positions)
        } else {
            // Records with lists (rare for vertices): walk them one by one.
            let mut positions = self.store.with_capacity(self.capacity(el));
            for index in 0..el.count {
                let at = self.pos;
                let mut p = [0.0; 3];
                for (k, prop) in el.props.iter().enumerate() {
                    match prop {
                        PropertyType::Scalar(t) => {
                            let n = scalar_size(t);
                            let b = self.take(el, index, at, n)?;
                            for (axis, &ia) in [ix, iy, iz].iter().enumerate() {
                                if ia == k {
                                    p[axis] = read_real::<E>(t, b);
                                }
                            }
                        }
                        PropertyType::List(c, t) => self.skip_list(el, index, at, c, t)?,
                    }
                }
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(self.err(
                        "vertex",
                        index,
                        at,
                        format!("coordinate is not a finite number: {p:?}"),
                    ));
                }
                positions.push(p);
            }
            Positions::Double(positions)
        };
        Ok(positions)
    }

    /// A capacity for `el.count` records that the rest of the file can actually hold, so that
    /// a header that lies about its counts cannot make us allocate without bound.
    fn capacity(&self, el: &ElementLayout) -> usize {
        let min_record: usize = el
            .props
            .iter()
            .map(|p| match p {
                PropertyType::Scalar(t) | PropertyType::List(t, _) => scalar_size(t),
            })
            .sum();
        let left = self.bytes.len() - self.pos;
        (el.count as usize).min(left / min_record.max(1))
    }

    /// Takes `n` bytes at the cursor, or fails with a truncation error for record `index`.
    #[inline(always)]
    fn take(&mut self, el: &ElementLayout, index: u64, at: usize, n: usize) -> Result<&'a [u8]> {
        let bytes: &'a [u8] = self.bytes;
        match bytes.get(self.pos..self.pos + n) {
            Some(b) => {
                self.pos += n;
                Ok(b)
            }
            None => Err(self.truncated(el, index, at)),
        }
    }

    fn list_len(
        &mut self,
        el: &ElementLayout,
        index: u64,
        at: usize,
        count_type: &ScalarType,
    ) -> Result<i64> {
        let b = self.take(el, index, at, scalar_size(count_type))?;
        Ok(read_int::<E>(count_type, b))
    }

    fn skip_list(
        &mut self,
        el: &ElementLayout,
        index: u64,
        at: usize,
        count_type: &ScalarType,
        item: &ScalarType,
    ) -> Result<()> {
        let n = self.list_len(el, index, at, count_type)?;
        if n < 0 {
            return Err(self.err(&el.name, index, at, format!("negative list length {n}")));
        }
        let bytes = (n as usize).saturating_mul(scalar_size(item));
        self.take(el, index, at, bytes).map(|_| ())
    }

    fn faces(&mut self, el: &ElementLayout, mesh: &mut Mesh) -> Result<()> {
        // From the header, so that a file that lists faces before vertices still checks.
        let vertex_count = self.layout.elements[self.layout.vertex].count;
        let corners_at = self.layout.corners;
        let (count_type, index_type) = match &el.props[corners_at] {
            PropertyType::List(c, i) => (c.clone(), i.clone()),
            PropertyType::Scalar(_) => unreachable!("the layout check refuses scalar corners"),
        };
        let index_size = scalar_size(&index_type);
        if let Some(triangles) = self.triangle_records(el, &count_type, &index_type, vertex_count) {
            mesh.triangles = triangles;
            mesh.polygons = el.count;
            return Ok(());
        }
        mesh.triangles.reserve(self.capacity(el));
        let mut corners: Vec<VertexId> = Vec::with_capacity(8);
        for index in 0..el.count {
            let at = self.pos;
            for (k, prop) in el.props.iter().enumerate() {
                if k != corners_at {
                    match prop {
                        PropertyType::Scalar(t) => {
                            self.take(el, index, at, scalar_size(t))?;
                        }
                        PropertyType::List(c, t) => self.skip_list(el, index, at, c, t)?,
                    }
                    continue;
                }
                let n = self.list_len(el, index, at, &count_type)?;
                if n < 3 {
                    return Err(self.err(
                        "face",
                        index,
                        at,
                        format!("a face needs at least 3 corners, this one has {n}"),
                    ));
                }
                let b = self.take(el, index, at, (n as usize).saturating_mul(index_size))?;
                corners.clear();
                for c in b.chunks_exact(index_size) {
                    let v = read_int::<E>(&index_type, c);
                    if v < 0 || v as u64 >= vertex_count {
                        return Err(self.err(
                            "face",
                            index,
                            at,
                            format!(
                                "corner index {v} is out of range (the file has {vertex_count} vertices)"
                            ),
                        ));
                    }
                    corners.push(v as VertexId);
                }
            }
            mesh.push_polygon(&corners);
        }
        checked_u32(mesh.triangles.len() as u64, "triangles", self.path)?;
        Ok(())
    }

    /// The fast path for the layout of nearly every large file: faces that are all
    /// triangles, with no list besides the corners, so that records have a fixed size and
    /// decode in parallel as a strided array. Returns `None` when the layout or the data do
    /// not fit (a polygon, a bad index, a short file); the general path then decodes the
    /// element and reports the first problem exactly.
    fn triangle_records(
        &mut self,
        el: &ElementLayout,
        count_type: &ScalarType,
        index_type: &ScalarType,
        vertex_count: u64,
    ) -> Option<Array<[VertexId; 3]>> {
        let mut before = 0;
        let mut stride = 0;
        for (k, p) in el.props.iter().enumerate() {
            let size = match p {
                PropertyType::Scalar(t) => scalar_size(t),
                PropertyType::List(..) if k == self.layout.corners => {
                    scalar_size(count_type) + 3 * scalar_size(index_type)
                }
                PropertyType::List(..) => return None,
            };
            if k < self.layout.corners {
                before += size;
            }
            stride += size;
        }
        let span = (el.count as usize).checked_mul(stride)?;
        let body = self.bytes.get(self.pos..self.pos.checked_add(span)?)?;
        let (cs, is) = (scalar_size(count_type), scalar_size(index_type));
        let count_ok = |r: &[u8]| read_int::<E>(count_type, r) == 3;
        let corner = |r: &[u8], k: usize| read_int::<E>(index_type, &r[cs + k * is..]);
        // The common layout (uchar count, 32-bit indices) gets its own loop without a
        // per-value type dispatch: this is the hot loop of reading a large scan.
        let common = *count_type == ScalarType::UChar
            && matches!(index_type, ScalarType::Int | ScalarType::UInt);
        let decode = |r: &[u8]| -> Option<[VertexId; 3]> {
            let r = &r[before..];
            let mut t = [0; 3];
            if common {
                if r[0] != 3 {
                    return None;
                }
                for (k, c) in t.iter_mut().enumerate() {
                    // A negative `int` reads as a huge `u32` and fails the range check.
                    let v = E::u32(r[1 + 4 * k..5 + 4 * k].try_into().unwrap());
                    if v as u64 >= vertex_count {
                        return None;
                    }
                    *c = v;
                }
                return Some(t);
            }
            if !count_ok(r) {
                return None;
            }
            for (k, c) in t.iter_mut().enumerate() {
                let v = corner(r, k);
                if v < 0 || v as u64 >= vertex_count {
                    return None;
                }
                *c = v as VertexId;
            }
            Some(t)
        };
        let triangles = decode_strided(self.store, body, stride, decode)?;
        self.pos += span;
        Some(triangles)
    }

    fn skip(&mut self, el: &ElementLayout) -> Result<()> {
        if let Some(stride) = Self::stride(el) {
            let span = self.fixed_span(el, stride)?;
            self.pos += span;
            return Ok(());
        }
        for index in 0..el.count {
            let at = self.pos;
            for prop in &el.props {
                match prop {
                    PropertyType::Scalar(t) => {
                        self.take(el, index, at, scalar_size(t))?;
                    }
                    PropertyType::List(c, t) => self.skip_list(el, index, at, c, t)?,
                }
            }
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// ASCII bodies, through ply-rs
// ---------------------------------------------------------------------------------------------

/// One record of an ASCII body as ply-rs hands it over: only what a mesh needs is kept.
#[derive(Default)]
struct AsciiRecord {
    xyz: [f64; 3],
    corners: Vec<i64>,
}

fn prop_real(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(v) => v as f64,
        Property::UChar(v) => v as f64,
        Property::Short(v) => v as f64,
        Property::UShort(v) => v as f64,
        Property::Int(v) => v as f64,
        Property::UInt(v) => v as f64,
        Property::Float(v) => v as f64,
        Property::Double(v) => v,
        _ => return None,
    })
}

fn prop_list(p: Property) -> Option<Vec<i64>> {
    fn widen<T: Into<i64>>(v: Vec<T>) -> Vec<i64> {
        v.into_iter().map(Into::into).collect()
    }
    Some(match p {
        Property::ListChar(v) => widen(v),
        Property::ListUChar(v) => widen(v),
        Property::ListShort(v) => widen(v),
        Property::ListUShort(v) => widen(v),
        Property::ListInt(v) => widen(v),
        Property::ListUInt(v) => widen(v),
        _ => return None,
    })
}

impl PropertyAccess for AsciiRecord {
    fn new() -> Self {
        AsciiRecord::default()
    }
    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        let axis = match name {
            "x" => Some(0),
            "y" => Some(1),
            "z" => Some(2),
            _ => None,
        };
        if let Some(axis) = axis {
            return match prop_real(&property) {
                Some(v) => {
                    self.xyz[axis] = v;
                    PropertyAccessResult::Set
                }
                None => PropertyAccessResult::Ignored,
            };
        }
        if FACE_LIST_NAMES.contains(&name) {
            if let Some(list) = prop_list(property) {
                self.corners = list;
                return PropertyAccessResult::Set;
            }
        }
        PropertyAccessResult::Ignored
    }
}

fn read_ascii(
    parser: &Parser<AsciiRecord>,
    reader: &mut Reader<Cursor<&[u8]>>,
    header: &Header,
    layout: &Layout,
    header_lines: u64,
    path: &Path,
    store: &Store,
) -> Result<Mesh> {
    let mut mesh = Mesh::new_in(store);
    // Line of the first record of the current element: one element record per line.
    let mut first_line = header_lines + 1;
    for (i, def) in header.elements.values().enumerate() {
        let records = parser
            .read_payload_for_element(reader, def, header)
            .map_err(|e| {
                let (element, position) = match e.line() {
                    Some(l) if (l as u64) >= first_line => (
                        Element::at(&def.name, l as u64 - first_line),
                        Position::Line(l as u64),
                    ),
                    Some(l) => (Element::named(&def.name), Position::Line(l as u64)),
                    None => (Element::named(&def.name), Position::Unknown),
                };
                Error::input(path, element, position, one_line_reason(&e.to_string()))
            })?;
        let line_of = |k: usize| Position::Line(first_line + k as u64);
        if i == layout.vertex {
            checked_u32(records.len() as u64, "vertices", path)?;
            mesh.positions = store.with_capacity(records.len());
            for (k, r) in records.iter().enumerate() {
                if !r.xyz.iter().all(|c| c.is_finite()) {
                    return Err(Error::input(
                        path,
                        Element::at("vertex", k as u64),
                        line_of(k),
                        format!("coordinate is not a finite number: {:?}", r.xyz),
                    ));
                }
                mesh.positions.push(r.xyz);
            }
        } else if Some(i) == layout.face {
            let n = layout.elements[layout.vertex].count as i64;
            let mut corners = Vec::with_capacity(8);
            for (k, r) in records.iter().enumerate() {
                let bad = |reason: String| {
                    Error::input(path, Element::at("face", k as u64), line_of(k), reason)
                };
                if r.corners.len() < 3 {
                    return Err(bad(format!(
                        "a face needs at least 3 corners, this one has {}",
                        r.corners.len()
                    )));
                }
                corners.clear();
                for &v in &r.corners {
                    if v < 0 || v >= n {
                        return Err(bad(format!(
                            "corner index {v} is out of range (the file has {n} vertices)"
                        )));
                    }
                    corners.push(v as VertexId);
                }
                mesh.push_polygon(&corners);
            }
            checked_u32(mesh.triangles.len() as u64, "triangles", path)?;
        }
        first_line += def.count as u64;
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n\
        property float x\nproperty float y\nproperty float z\nelement face 1\n\
        property list uchar int vertex_indices\nend_header\n";

    fn triangle(corners: [i32; 3]) -> Vec<u8> {
        let mut bytes = HEADER.as_bytes().to_vec();
        for p in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
            for c in p {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        bytes.push(3);
        for c in corners {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
        bytes
    }

    #[test]
    fn header_counts_name_the_vertex_and_face_elements() {
        assert_eq!(header_counts(HEADER.as_bytes()), Some((3, 1)));
        let cloud = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\n\
                     property float y\nproperty float z\nend_header\n";
        assert_eq!(header_counts(cloud.as_bytes()), Some((5, 0)));
        assert_eq!(header_counts(b"OFF\n3 1 0\n"), None);
    }

    #[test]
    fn a_binary_body_is_read_and_a_bad_index_is_named() {
        let path = Path::new("t.ply");
        let store = Store::in_memory();
        let mesh = parse(&triangle([0, 1, 2]), path, &store).unwrap();
        assert_eq!(mesh.vertex_count(), 3);
        assert_eq!(mesh.triangles.len(), 1);
        assert_eq!(mesh.positions[1], [1.0, 0.0, 0.0]);
        let err = parse(&triangle([0, 1, 7]), path, &store)
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("t.ply"), "{err}");
        assert!(err.contains("face 0"), "{err}");
        assert!(err.contains('7'), "{err}");
    }
}
