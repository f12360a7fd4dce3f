//! The one door through which files are memory-mapped.
//!
//! Mapping is `unsafe` in Rust because another process could change or truncate the file
//! while it is mapped, which would change memory under our feet (or raise SIGBUS on access
//! past a new end). That promise cannot be checked; it is passed up to the user: hantun's
//! documentation says that input files must not be modified while hantun reads them, as
//! ripgrep and every other mmap-based tool do. Standard input and files that cannot be mapped
//! (pipes, character devices, empty files) are read into memory instead.

use std::fs::File;
use std::io::Read;
use std::ops::Deref;
use std::path::Path;

use crate::error::{Error, Result};

/// The bytes of an input: a read-only memory map of a file, or an owned buffer.
pub enum Bytes {
    /// A read-only map of a regular file.
    Mapped(memmap2::Mmap),
    /// Bytes read into memory (standard input, pipes, empty files).
    Owned(Vec<u8>),
}

impl Deref for Bytes {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            Bytes::Mapped(m) => m,
            Bytes::Owned(v) => v,
        }
    }
}

impl Bytes {
    /// Maps `path` read-only, or reads it into memory when it is not a regular non-empty
    /// file.
    ///
    /// The file must not be modified while the returned value is alive (see the module
    /// docs).
    pub fn open(path: &Path) -> Result<Bytes> {
        let open_err = |source| Error::Open {
            path: path.to_path_buf(),
            source,
        };
        let file = File::open(path).map_err(open_err)?;
        let meta = file.metadata().map_err(open_err)?;
        if meta.is_dir() {
            return Err(open_err(std::io::Error::other("is a directory")));
        }
        if meta.is_file() && meta.len() > 0 {
            // SAFETY: the map is read-only and private to this process; the caller (and
            // hantun's documentation) promises that the file is not modified or truncated
            // while it is mapped, which is the condition for the bytes to stay valid.
            let map = unsafe { memmap2::Mmap::map(&file) }.map_err(open_err)?;
            #[cfg(unix)]
            {
                // The decoders walk the file front to back once.
                let _ = map.advise(memmap2::Advice::Sequential);
            }
            return Ok(Bytes::Mapped(map));
        }
        let mut buf = Vec::new();
        let mut file = file;
        file.read_to_end(&mut buf).map_err(open_err)?;
        Ok(Bytes::Owned(buf))
    }

    /// Maps a file that this process created and alone can reach (an unnamed temporary
    /// file, such as decompressed input), read-only.
    pub fn of_file(file: File) -> std::io::Result<Bytes> {
        if file.metadata()?.len() == 0 {
            return Ok(Bytes::Owned(Vec::new()));
        }
        // SAFETY: the file has no name (or one only this process knows) and is never
        // written again after this point, so its bytes cannot change while mapped.
        let map = unsafe { memmap2::Mmap::map(&file) }?;
        Ok(Bytes::Mapped(map))
    }

    /// Reads all of standard input into memory (a pipe cannot be mapped).
    pub fn stdin() -> Result<Bytes> {
        let mut buf = Vec::new();
        std::io::stdin()
            .lock()
            .read_to_end(&mut buf)
            .map_err(|source| Error::Open {
                path: "-".into(),
                source,
            })?;
        Ok(Bytes::Owned(buf))
    }
}
