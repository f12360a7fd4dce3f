//! Mesh input: the first stage of the pipeline.
//!
//! Files are memory-mapped and decoded in place (see [`crate::storage::mmap`]); `-` reads
//! standard input into memory. Formats: PLY (ASCII and binary), OFF, OBJ and STL (binary and
//! ASCII), each also gzip-compressed (by the `.gz` suffix or the gzip magic bytes). The
//! format is recognised by the file's first bytes where it has a signature (`ply`, `OFF`,
//! `solid ... facet`), then by the file name's extension, then by the layout (a binary STL's
//! size, OBJ's line keywords), so that a mislabelled file still reads; [`Format`] can also
//! be given (`--format`, needed for standard input without a signature).

pub mod obj;
pub mod off;
pub mod ply;
pub mod stl;

use std::io::Read as _;
use std::path::Path;

use crate::error::{Element, Error, Position, Result};
use crate::mesh::{CompactMesh, Mesh, Positions};
use crate::storage::{Bytes, Store};

/// The input formats this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Format {
    /// Stanford PLY: ASCII, binary little-endian or binary big-endian.
    Ply,
    /// Object File Format (ASCII), the original ReebHanTun program's input.
    Off,
    /// Wavefront OBJ (`v` and `f` lines).
    Obj,
    /// STL, binary or ASCII: a triangle soup, welded by exact position.
    Stl,
}

impl Format {
    /// The format's usual name (`ply`, `off`, `obj`, `stl`).
    pub fn name(self) -> &'static str {
        match self {
            Format::Ply => "ply",
            Format::Off => "off",
            Format::Obj => "obj",
            Format::Stl => "stl",
        }
    }

    /// Recognises the format from a signature in the first bytes (`ply`, `OFF`, an ASCII
    /// STL's `solid` and `facet`); the file name is not trusted, since pipelines often
    /// mislabel files.
    pub fn detect(bytes: &[u8]) -> Option<Format> {
        let head = &bytes[..bytes.len().min(64)];
        let text = String::from_utf8_lossy(head);
        let first = text.split_ascii_whitespace().next().unwrap_or("");
        if first == "ply" {
            Some(Format::Ply)
        } else if first.ends_with("OFF") {
            Some(Format::Off)
        } else if stl::is_ascii(bytes) {
            Some(Format::Stl)
        } else {
            None
        }
    }

    /// The format a file name's extension names (`.ply`, `.off`, `.obj`, `.stl`, any case,
    /// after a `.gz` suffix is taken off).
    pub fn from_extension(path: &Path) -> Option<Format> {
        let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
        let name = name.strip_suffix(".gz").unwrap_or(&name);
        let ext = name.rsplit_once('.')?.1;
        match ext {
            "ply" => Some(Format::Ply),
            "off" => Some(Format::Off),
            "obj" => Some(Format::Obj),
            "stl" => Some(Format::Stl),
            _ => None,
        }
    }

    /// The format by layout when there is neither a signature nor a known extension: a file
    /// whose size matches a binary STL's triangle count, or text whose first keyword is one
    /// of OBJ's.
    fn guess(bytes: &[u8]) -> Option<Format> {
        if stl::is_binary(bytes) {
            return Some(Format::Stl);
        }
        let head = &bytes[..bytes.len().min(4096)];
        let first = head
            .split(|&b| b == b'\n')
            .map(|l| l.split(|&b| b == b'#').next().unwrap_or(&[]))
            .find_map(|l| l.split(|b| b.is_ascii_whitespace()).find(|t| !t.is_empty()))?;
        const OBJ: [&[u8]; 9] = [
            b"v", b"vn", b"vt", b"f", b"o", b"g", b"s", b"mtllib", b"usemtl",
        ];
        OBJ.contains(&first).then_some(Format::Obj)
    }
}

/// What a read found out about its input besides the mesh.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadReport {
    /// The format the data was read as.
    pub format: Format,
    /// Whether the data was gzip-compressed.
    pub compressed: bool,
    /// Things the user should know (STL corners welded into vertices).
    pub notes: Vec<String>,
}

/// Refuses a mesh without triangles, for the commands that need a surface (`loops`,
/// `verify`, `render`): a point cloud passed by mistake would otherwise look like an empty,
/// genus-0 surface and pass silently. `hantun info` reports such a file instead.
///
/// # Errors
/// [`Error::Input`] naming `path` and saying how many vertices (and, when every face was
/// degenerate, how many faces) the file has.
///
/// # Example
/// ```
/// use std::path::Path;
/// let cloud = hantun::input::read_bytes(b"OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", Path::new("c.off"), None)?;
/// let e = hantun::input::require_faces(Path::new("c.off"), cloud.vertex_count(), cloud.triangles.len(), cloud.polygons).unwrap_err();
/// assert!(e.to_string().contains("no faces"), "{e}");
/// assert!(e.is_bad_input());
/// # Ok::<(), hantun::Error>(())
/// ```
pub fn require_faces(path: &Path, vertices: usize, triangles: usize, polygons: u64) -> Result<()> {
    if triangles > 0 {
        return Ok(());
    }
    let reason = if polygons > 0 {
        format!(
            "the file has no faces left: all {polygons} of its faces are degenerate (a repeated vertex), over {vertices} vertices"
        )
    } else if vertices == 0 {
        "the file has no faces (and no vertices): it is empty; a surface of triangles is needed"
            .to_string()
    } else {
        format!("the file has no faces, only {vertices} vertices (a point cloud?); a surface of triangles is needed")
    };
    Err(Error::input(
        path,
        Element::named("face"),
        Position::Unknown,
        reason,
    ))
}

/// Reads the mesh in `path` (`-` for standard input) as [`read_mesh_in`] does, in the given
/// format or the one the data shows, and says what it found.
///
/// # Errors
/// As [`read_mesh`].
pub fn read(path: &Path, format: Option<Format>, store: &Store) -> Result<(Mesh, ReadReport)> {
    read_as(path, format, store, false).map(|(mesh, report)| (mesh.into_mesh(), report))
}

/// [`read`] with the positions in the precision they carry ([`CompactMesh`]): a binary PLY
/// of `float` coordinates is decoded straight into single precision, other input narrowed
/// where that is exact. The values are the same as [`read`]'s.
///
/// # Errors
/// As [`read_mesh`].
///
/// # Example
/// ```
/// use hantun::mesh::Positions;
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("tetra.off");
/// std::fs::write(&path, "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 0.5\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n").unwrap();
/// let (mesh, _) = hantun::input::read_compact(&path, None, &hantun::storage::Store::in_memory())?;
/// assert!(matches!(mesh.positions, Positions::Single(_)));
/// assert_eq!(mesh.positions.get(3), [0.0, 0.0, 0.5]);
/// # Ok::<(), hantun::Error>(())
/// ```
pub fn read_compact(
    path: &Path,
    format: Option<Format>,
    store: &Store,
) -> Result<(CompactMesh, ReadReport)> {
    read_as(path, format, store, true)
}

fn read_as(
    path: &Path,
    format: Option<Format>,
    store: &Store,
    narrow: bool,
) -> Result<(CompactMesh, ReadReport)> {
    let bytes = if path.as_os_str() == "-" {
        Bytes::stdin()?
    } else {
        Bytes::open(path)?
    };
    read_bytes_report(&bytes, path, format, store, narrow)
}

/// The vertex and face counts that the header of the mesh in `path` declares, as far as its
/// format has them (PLY and OFF both; a binary STL its triangles, with 0 vertices; OBJ and
/// ASCII STL none), read from the first bytes only, decompressed when gzip: for a check of
/// the memory budget before the file is read. Counts are capped by what a file of its size
/// could hold, so a header that lies cannot ask for more. `None` for standard input, a file
/// that cannot be opened or a header that cannot be read (the read then says why).
pub fn header_counts(path: &Path, format: Option<Format>) -> Option<(u64, u64)> {
    if path.as_os_str() == "-" {
        return None;
    }
    let bytes = Bytes::open(path).ok()?;
    let gz = is_gzip(path, &bytes);
    // Each record takes a few bytes; gzip expands data at most about a thousandfold.
    let cap = bytes.len() as u64 / 6 * if gz { 1032 } else { 1 };
    let mut head = Vec::new();
    let head: &[u8] = if gz {
        let decoder = flate2::read::MultiGzDecoder::new(&bytes[..]);
        decoder.take(1 << 20).read_to_end(&mut head).ok()?;
        &head
    } else {
        &bytes[..]
    };
    let format = format
        .or_else(|| Format::detect(head))
        .or_else(|| Format::from_extension(path))?;
    let (v, f) = match format {
        Format::Ply => ply::header_counts(head)?,
        Format::Off => off::header_counts(head, path)?,
        Format::Stl if !gz && stl::is_binary(head) => {
            (0, u32::from_le_bytes(head[80..84].try_into().ok()?) as u64)
        }
        Format::Stl | Format::Obj => return None,
    };
    Some((v.min(cap), f.min(cap)))
}

/// Whether `bytes` are gzip data: the magic bytes, or a `.gz` name.
fn is_gzip(path: &Path, bytes: &[u8]) -> bool {
    path.to_string_lossy().to_ascii_lowercase().ends_with(".gz") || bytes.starts_with(&[0x1f, 0x8b])
}

/// Decodes `bytes`, decompressing them first when they are gzip data (the magic bytes, or a
/// `.gz` name); positions narrowed where exact when `narrow` says so.
fn read_bytes_report(
    bytes: &[u8],
    path: &Path,
    format: Option<Format>,
    store: &Store,
    narrow: bool,
) -> Result<(CompactMesh, ReadReport)> {
    let (mut mesh, report) = if is_gzip(path, bytes) {
        let plain = gunzip(bytes, path, store)?;
        let (mesh, mut report) = decode(&plain, path, format, store, narrow)?;
        report.compressed = true;
        (mesh, report)
    } else {
        decode(bytes, path, format, store, narrow)?
    };
    if narrow {
        if let Positions::Double(p) = mesh.positions {
            // What was read in double precision (text formats, STL, PLY of other types)
            // is narrowed after the read: a pass, where exact.
            mesh.positions = Positions::narrow(p);
        }
    }
    Ok((mesh, report))
}

/// Decompresses gzip data: into a spill file of the store's work directory in a bounded run
/// (so the decompressed mesh is page cache, not heap), else into memory.
fn gunzip(bytes: &[u8], path: &Path, store: &Store) -> Result<Bytes> {
    let bad = |e: std::io::Error| {
        Error::input(
            path,
            Element::named("file"),
            Position::Unknown,
            format!("not valid gzip data: {e}"),
        )
    };
    let mut decoder = flate2::read::MultiGzDecoder::new(bytes);
    if let Some(dir) = store.work_dir() {
        let write_err = |source| Error::Write {
            path: dir.to_path_buf(),
            source,
        };
        let mut file = tempfile::tempfile_in(dir).map_err(write_err)?;
        std::io::copy(&mut decoder, &mut file).map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidInput | std::io::ErrorKind::InvalidData => bad(e),
            std::io::ErrorKind::UnexpectedEof => bad(e),
            _ => write_err(e),
        })?;
        return Bytes::of_file(file).map_err(write_err);
    }
    let mut plain = Vec::new();
    decoder.read_to_end(&mut plain).map_err(bad)?;
    Ok(Bytes::Owned(plain))
}

fn decode(
    bytes: &[u8],
    path: &Path,
    format: Option<Format>,
    store: &Store,
    narrow: bool,
) -> Result<(CompactMesh, ReadReport)> {
    if bytes.is_empty() {
        return Err(Error::input(
            path,
            Element::named("file"),
            Position::Byte(0),
            "the file is empty",
        ));
    }
    let named = Format::from_extension(path);
    if format.is_none() && Format::detect(bytes).is_none() {
        // PLY and OFF always start with their signature: a file named so without it is
        // something else, and saying so beats a parser's complaint about its bytes.
        if let Some(f @ (Format::Ply | Format::Off)) = named {
            return Err(Error::input(
                path,
                Element::named("file"),
                Position::Byte(0),
                format!(
                    "not a {} file: it does not start with `{}`",
                    f.name().to_uppercase(),
                    if f == Format::Ply { "ply" } else { "OFF" }
                ),
            ));
        }
    }
    let format = format
        .or_else(|| Format::detect(bytes))
        .or(named)
        .or_else(|| Format::guess(bytes))
        .ok_or_else(|| {
            Error::input(
                path,
                Element::named("file"),
                Position::Byte(0),
                "not a PLY, OFF, OBJ or STL file (no signature, no known extension; --format names the format)",
            )
        })?;
    let mut report = ReadReport {
        format,
        compressed: false,
        notes: Vec::new(),
    };
    let mesh = match format {
        Format::Ply => return Ok((ply::parse_as(bytes, path, store, narrow)?, report)),
        Format::Off => off::parse(bytes, path, store)?,
        Format::Obj => obj::parse(bytes, path, store)?,
        Format::Stl => {
            let (mesh, w) = stl::parse(bytes, path, store)?;
            report.notes.push(format!(
                "STL: {} triangle corners were welded into {} vertices by exact position",
                w.corners, w.vertices
            ));
            mesh
        }
    };
    Ok((CompactMesh::from_double(mesh), report))
}

/// Reads the mesh in `path` (`-` for standard input), in the format its content shows.
///
/// # Errors
/// [`Error::Open`] when the file cannot be read, [`Error::Input`] (naming the element and
/// the byte or line) when its content is malformed.
///
/// # Complexity
/// One pass over the file. Memory: the decoded arrays (24 bytes per vertex, 12 per
/// triangle); the file itself is mapped, not copied (standard input is read into memory).
///
/// # Example
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("square.ply");
/// // A quad: read as a fan of two triangles.
/// let ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
///            property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
///            end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
/// std::fs::write(&path, ply).unwrap();
/// let mesh = hantun::input::read_mesh(&path)?;
/// assert_eq!(mesh.positions[2], [1.0, 1.0, 0.0]);
/// assert_eq!(&mesh.triangles[..], &[[0, 1, 2], [0, 2, 3]]);
/// assert_eq!(mesh.polygons, 1);
///
/// // A malformed file is an input error that names the file and the element.
/// std::fs::write(&path, ply.replace("4 0 1 2 3", "4 0 1 2 9")).unwrap();
/// let err = hantun::input::read_mesh(&path).unwrap_err();
/// assert!(err.is_bad_input());
/// assert!(err.to_string().contains("square.ply") && err.to_string().contains("face 0"), "{err}");
/// # Ok::<(), hantun::Error>(())
/// ```
pub fn read_mesh(path: &Path) -> Result<Mesh> {
    read_mesh_in(path, &Store::in_memory())
}

/// [`read_mesh`] with the mesh's arrays from `store` (spill files in a bounded run).
pub fn read_mesh_in(path: &Path, store: &Store) -> Result<Mesh> {
    read(path, None, store).map(|(mesh, _)| mesh)
}

/// Decodes a mesh from bytes; `path` names the data in error messages (and its extension
/// helps recognise the format), and `format` overrides detection. Gzip data is
/// decompressed first.
///
/// # Example
/// ```
/// use hantun::input::{read_bytes, Format};
/// let off = b"OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";
/// let mesh = read_bytes(off, "tetra.off".as_ref(), None)?;
/// assert_eq!((mesh.positions.len(), mesh.triangles.len()), (4, 4));
/// assert_eq!(Format::detect(off), Some(Format::Off));
/// // Not a mesh at all.
/// assert!(read_bytes(b"hello", "x.txt".as_ref(), None).unwrap_err().is_bad_input());
/// # Ok::<(), hantun::Error>(())
/// ```
pub fn read_bytes(bytes: &[u8], path: &Path, format: Option<Format>) -> Result<Mesh> {
    read_bytes_in(bytes, path, format, &Store::in_memory())
}

/// [`read_bytes`] with the mesh's arrays from `store`.
pub fn read_bytes_in(
    bytes: &[u8],
    path: &Path,
    format: Option<Format>,
    store: &Store,
) -> Result<Mesh> {
    read_bytes_report(bytes, path, format, store, false).map(|(mesh, _)| mesh.into_mesh())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write as _;

    fn write(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        path
    }

    const TETRA_OFF: &str =
        "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";

    #[test]
    fn header_counts_read_ply_off_and_binary_stl_headers() {
        let dir = tempfile::tempdir().unwrap();
        let ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
                   property float z\nelement face 4\nproperty list uchar int vertex_indices\n\
                   end_header\n";
        let mut body = String::from(ply);
        body.push_str(&"0 0 0\n".repeat(4));
        body.push_str(&"3 0 1 2\n".repeat(4));
        let p = write(dir.path(), "t.ply", body.as_bytes());
        assert_eq!(header_counts(&p, None), Some((4, 4)));
        let p = write(dir.path(), "t.off", TETRA_OFF.as_bytes());
        assert_eq!(header_counts(&p, None), Some((4, 4)));
        // Gzip: the header is read from the decompressed start.
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        gz.write_all(TETRA_OFF.as_bytes()).unwrap();
        let p = write(dir.path(), "t.off.gz", &gz.finish().unwrap());
        assert_eq!(header_counts(&p, None), Some((4, 4)));
        // A binary STL: its triangle count, no vertex count.
        let mut stl = vec![0u8; 80];
        stl.extend_from_slice(&2u32.to_le_bytes());
        stl.resize(84 + 2 * 50, 0);
        let p = write(dir.path(), "t.stl", &stl);
        assert_eq!(header_counts(&p, None), Some((0, 2)));
    }

    #[test]
    fn header_counts_are_none_without_a_header_and_capped_by_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(dir.path(), "t.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        assert_eq!(header_counts(&p, None), None);
        assert_eq!(header_counts(Path::new("-"), None), None);
        assert_eq!(header_counts(&dir.path().join("missing.ply"), None), None);
        // A header that claims more than its file could hold asks for no more than that.
        let lie = "OFF\n4000000000 4000000000 0\n";
        let p = write(dir.path(), "lie.off", lie.as_bytes());
        let cap = lie.len() as u64 / 6;
        assert_eq!(header_counts(&p, None), Some((cap, cap)));
    }
}
