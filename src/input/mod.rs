//! Mesh input: the first stage of the pipeline.
//!
//! Files are memory-mapped and decoded in place (see [`crate::storage::mmap`]); `-` reads
//! standard input into memory. The format is recognised by the file's first bytes (`ply`,
//! `OFF`), not by its name, so that a mislabelled file still reads.

pub mod off;
pub mod ply;

use std::path::Path;

use crate::error::{Element, Error, Position, Result};
use crate::mesh::Mesh;
use crate::storage::{Bytes, Store};

/// The input formats this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Format {
    /// Stanford PLY: ASCII, binary little-endian or binary big-endian.
    Ply,
    /// Object File Format (ASCII), the original ReebHanTun program's input.
    Off,
}

impl Format {
    /// Recognises the format from the first bytes of the data (`ply` or `OFF`); the file
    /// name is not trusted, since pipelines often mislabel files.
    pub fn detect(bytes: &[u8]) -> Option<Format> {
        let head = &bytes[..bytes.len().min(64)];
        let text = String::from_utf8_lossy(head);
        let first = text.split_ascii_whitespace().next().unwrap_or("");
        if first == "ply" {
            Some(Format::Ply)
        } else if first.ends_with("OFF") {
            Some(Format::Off)
        } else {
            None
        }
    }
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
    let bytes = if path.as_os_str() == "-" {
        Bytes::stdin()?
    } else {
        Bytes::open(path)?
    };
    read_bytes_in(&bytes, path, None, store)
}

/// Decodes a mesh from bytes; `path` names the data in error messages, and `format`
/// overrides detection.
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
    if bytes.is_empty() {
        return Err(Error::input(
            path,
            Element::named("file"),
            Position::Byte(0),
            "the file is empty",
        ));
    }
    match format.or_else(|| Format::detect(bytes)) {
        Some(Format::Ply) => ply::parse(bytes, path, store),
        Some(Format::Off) => off::parse(bytes, path, store),
        None => Err(Error::input(
            path,
            Element::named("file"),
            Position::Byte(0),
            "not a PLY or OFF file (the first line is neither `ply` nor `OFF`)",
        )),
    }
}
