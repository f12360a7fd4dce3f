//! Output: the views of a loops file (OBJ line elements, PLY edges, legacy VTK lines) and
//! atomic writes.
//!
//! The loops file itself (`hantun-loops/1`, its types and JSON) is [`crate::schema`]. Files
//! are written to an unnamed file in the target's directory and linked into place
//! ([`write_atomic`]), so that a reader never sees half a file, and an error or a kill leaves
//! the target untouched and nothing beside it.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};
use crate::schema::{LoopsFile, HANDLE_COLOR, TUNNEL_COLOR};

impl LoopsFile {
    /// The loops as an OBJ file over all input vertices: one `l a b` element per edge
    /// (MeshLab reads only the first segment of a longer `l` line), each loop its own
    /// object `o handle_i` / `o tunnel_i` (Blender imports each as an object) and group of
    /// the same name (for readers that split by group only).
    pub fn to_obj(&self, positions: &[[f64; 3]]) -> String {
        let mut s = String::with_capacity(positions.len() * 40);
        s.push_str(
            "# hantun loops: handles and tunnels as line elements over the input vertices\n",
        );
        for p in positions {
            s.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
        }
        for (family, loops) in [("handle", &self.handles), ("tunnel", &self.tunnels)] {
            for (i, l) in loops.iter().enumerate() {
                s.push_str(&format!("o {family}_{i}\ng {family}_{i}\n"));
                for c in &l.cycles {
                    for k in 0..c.len() {
                        s.push_str(&format!("l {} {}\n", c[k] + 1, c[(k + 1) % c.len()] + 1));
                    }
                }
            }
        }
        s
    }

    /// The loop edges in file order: handles first, each loop's walks in order, each walk
    /// from its first vertex round to it again. Yields `(family, loop index, a, b)`, family
    /// 0 for handles and 1 for tunnels. Every view lists its edges in this order.
    fn loop_edges(&self) -> impl Iterator<Item = (u8, u32, u32, u32)> + '_ {
        [(0u8, &self.handles), (1u8, &self.tunnels)]
            .into_iter()
            .flat_map(|(family, loops)| {
                loops.iter().enumerate().flat_map(move |(i, l)| {
                    l.cycles.iter().flat_map(move |c| {
                        (0..c.len()).map(move |k| (family, i as u32, c[k], c[(k + 1) % c.len()]))
                    })
                })
            })
    }

    /// The number of loop edges over both families.
    fn loop_edge_count(&self) -> usize {
        self.handles
            .iter()
            .chain(&self.tunnels)
            .flat_map(|l| &l.cycles)
            .map(Vec::len)
            .sum()
    }

    /// The mesh and its loops as a binary little-endian PLY file: the input vertices
    /// (`float x, y, z`), the triangles (`list uchar int vertex_indices`), one `edge`
    /// element (`int vertex1, vertex2`) per loop edge, and beside it, in the same order, one
    /// `loop_edge` element (`uchar family; int loop; uchar red, green, blue`): family 0 for
    /// handles and 1 for tunnels, the loop's index in its family, and [`HANDLE_COLOR`] or
    /// [`TUNNEL_COLOR`]. Indices are `uint` beyond 2^31 - 1 vertices.
    ///
    /// The edges carry no other property because readers that take `edge` as an (n, 2)
    /// array (trimesh) fail on any extra one; the families live in their own element,
    /// which readers that do not know it skip (MeshLab, Blender).
    ///
    /// # Example
    /// ```
    /// let shape = hantun_gen::torus(&hantun_gen::TorusParams::default());
    /// let mesh = hantun::Mesh { positions: shape.positions.into(), triangles: shape.faces.into(), polygons: 0 };
    /// let loops = hantun::pipeline::find_loops(&mesh, "torus.ply".as_ref(), &Default::default())?;
    /// let ply = loops.to_ply(&mesh.positions, &mesh.triangles);
    /// let text = String::from_utf8_lossy(&ply[..600]);
    /// let edges: usize = loops.handles.iter().chain(&loops.tunnels)
    ///     .flat_map(|l| &l.cycles).map(|c| c.len()).sum();
    /// assert!(text.contains(&format!("element edge {edges}\nproperty int vertex1\nproperty int vertex2\nelement loop_edge {edges}\n")));
    /// # Ok::<(), hantun::Error>(())
    /// ```
    pub fn to_ply(&self, positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<u8> {
        let edges = self.loop_edge_count();
        let index = if positions.len() <= i32::MAX as usize {
            "int"
        } else {
            "uint"
        };
        let header = format!(
            "ply\nformat binary_little_endian 1.0\ncomment hantun loops: handles and tunnels as edges; loop_edge gives each edge's family (0 handle, 1 tunnel), loop and color\n\
             element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
             element face {}\nproperty list uchar {index} vertex_indices\n\
             element edge {edges}\nproperty {index} vertex1\nproperty {index} vertex2\n\
             element loop_edge {edges}\nproperty uchar family\nproperty int loop\n\
             property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
            positions.len(),
            triangles.len()
        );
        let mut out = Vec::with_capacity(
            header.len() + positions.len() * 12 + triangles.len() * 13 + edges * 16,
        );
        out.extend_from_slice(header.as_bytes());
        for p in positions {
            for c in p {
                out.extend_from_slice(&(*c as f32).to_le_bytes());
            }
        }
        for t in triangles {
            out.push(3);
            for &v in t {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        for (_, _, a, b) in self.loop_edges() {
            out.extend_from_slice(&a.to_le_bytes());
            out.extend_from_slice(&b.to_le_bytes());
        }
        for (family, loop_index, _, _) in self.loop_edges() {
            out.push(family);
            out.extend_from_slice(&loop_index.to_le_bytes());
            out.extend_from_slice(&[HANDLE_COLOR, TUNNEL_COLOR][family as usize]);
        }
        out
    }

    /// The loops as a binary legacy VTK file (version 4.2), an `UNSTRUCTURED_GRID` whose
    /// points are all input vertices (`double`) and whose cells are one line (VTK cell type
    /// 3, two points) per loop edge, in the order of [`LoopsFile::to_ply`]'s edges, with
    /// the cell data `family` (0 handle, 1 tunnel) and `loop` (the loop's index in its
    /// family), both `int`.
    ///
    /// An unstructured grid rather than `POLYDATA`, because meshio's legacy reader reads
    /// only the grids; ParaView and pyvista read either.
    ///
    /// # Errors
    /// [`Error::Options`] when the mesh has more than 2^31 - 1 vertices: legacy VTK cells
    /// hold 32-bit signed indices.
    ///
    /// # Example
    /// ```
    /// let shape = hantun_gen::torus(&hantun_gen::TorusParams::default());
    /// let mesh = hantun::Mesh { positions: shape.positions.into(), triangles: shape.faces.into(), polygons: 0 };
    /// let loops = hantun::pipeline::find_loops(&mesh, "torus.ply".as_ref(), &Default::default())?;
    /// let vtk = loops.to_vtk(&mesh.positions)?;
    /// assert!(vtk.starts_with(b"# vtk DataFile Version 4.2\n"));
    /// # Ok::<(), hantun::Error>(())
    /// ```
    pub fn to_vtk(&self, positions: &[[f64; 3]]) -> Result<Vec<u8>> {
        if positions.len() > i32::MAX as usize {
            return Err(Error::Options(format!(
                "the VTK view cannot index {} vertices (legacy VTK cells hold 32-bit indices)",
                positions.len()
            )));
        }
        let edges = self.loop_edge_count();
        let mut out = Vec::with_capacity(400 + positions.len() * 24 + edges * 28);
        // Legacy VTK binary data is big-endian, and each block ends with a newline.
        out.extend_from_slice(
            format!(
                "# vtk DataFile Version 4.2\nhantun loops: one line cell per loop edge; cell data family (0 handle, 1 tunnel) and loop\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS {} double\n",
                positions.len()
            )
            .as_bytes(),
        );
        for p in positions {
            for c in p {
                out.extend_from_slice(&c.to_be_bytes());
            }
        }
        out.extend_from_slice(format!("\nCELLS {edges} {}\n", 3 * edges).as_bytes());
        for (_, _, a, b) in self.loop_edges() {
            for v in [2, a as i32, b as i32] {
                out.extend_from_slice(&v.to_be_bytes());
            }
        }
        out.extend_from_slice(format!("\nCELL_TYPES {edges}\n").as_bytes());
        for _ in 0..edges {
            out.extend_from_slice(&3i32.to_be_bytes());
        }
        out.extend_from_slice(
            format!("\nCELL_DATA {edges}\nSCALARS family int 1\nLOOKUP_TABLE default\n").as_bytes(),
        );
        for (family, _, _, _) in self.loop_edges() {
            out.extend_from_slice(&(family as i32).to_be_bytes());
        }
        out.extend_from_slice(b"\nSCALARS loop int 1\nLOOKUP_TABLE default\n");
        for (_, loop_index, _, _) in self.loop_edges() {
            out.extend_from_slice(&(loop_index as i32).to_be_bytes());
        }
        out.push(b'\n');
        Ok(out)
    }
}

/// Writes `bytes` to `path` atomically: the target shows either its old content or all of the
/// new one, and nothing else is left in its directory, even when the process is killed
/// (`SIGKILL`) while writing. `-` writes to standard output.
///
/// On Linux the bytes go to an unnamed file in the target's directory (`O_TMPFILE`), flushed,
/// then linked into place: under the target's name when there is none yet, otherwise under a
/// temporary name that is renamed over the target at once (a kill in the microseconds
/// between the two leaves that name behind). Where `O_TMPFILE` is not supported, a named
/// temporary file beside the target is written and renamed. Either way an error leaves the
/// target as it was, and a full file system is an error, not a truncated output.
///
/// # Example
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("out.txt");
/// hantun::output::write_atomic(&path, b"first")?;
/// hantun::output::write_atomic(&path, b"second")?;
/// assert_eq!(std::fs::read(&path).unwrap(), b"second");
/// // A directory that does not exist: an error, and nothing is created.
/// let missing = dir.path().join("no/such/dir/out.txt");
/// assert!(hantun::output::write_atomic(&missing, b"x").is_err());
/// assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
/// # Ok::<(), hantun::Error>(())
/// ```
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let err = |source: std::io::Error| Error::Write {
        path: path.to_path_buf(),
        source,
    };
    if path.as_os_str() == "-" {
        let mut out = std::io::stdout().lock();
        out.write_all(bytes).map_err(err)?;
        return out.flush().map_err(err);
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    #[cfg(target_os = "linux")]
    if unnamed::write(dir, path, bytes).map_err(err)? {
        return Ok(());
    }
    let mut builder = tempfile::Builder::new();
    builder.prefix(".hantun-").suffix(".tmp");
    // A temporary file is private (0600) by default; the result is an ordinary output, so
    // it gets the mode any new file gets (0666 less the umask), as `cp` or a shell
    // redirection would give it.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(err)?;
    tmp.write_all(bytes).map_err(err)?;
    tmp.as_file().sync_all().map_err(err)?;
    tmp.persist(path).map_err(|e| err(e.error))?;
    Ok(())
}

/// Outputs through unnamed files (`O_TMPFILE`), linked into place once complete.
#[cfg(target_os = "linux")]
mod unnamed {
    use std::fs::File;
    use std::io::{self, Write};
    use std::os::fd::AsRawFd;
    use std::path::Path;

    use rustix::fs::{linkat, openat, AtFlags, Mode, OFlags, CWD};
    use rustix::io::Errno;

    /// Writes `bytes` to `path` through an unnamed file in `dir`; `Ok(false)` when the file
    /// system cannot make unnamed files (the caller then falls back to a named one).
    pub(super) fn write(dir: &Path, path: &Path, bytes: &[u8]) -> io::Result<bool> {
        // The kernel applies the umask to this mode, as for any new file.
        let fd = match openat(
            CWD,
            dir,
            OFlags::TMPFILE | OFlags::WRONLY | OFlags::CLOEXEC,
            Mode::from_raw_mode(0o666),
        ) {
            Ok(fd) => fd,
            // Kernels and file systems without O_TMPFILE.
            Err(Errno::OPNOTSUPP | Errno::ISDIR | Errno::INVAL) => return Ok(false),
            Err(e) => return Err(e.into()),
        };
        let mut file = File::from(fd);
        file.write_all(bytes)?;
        file.sync_all()?;
        // linkat(AT_EMPTY_PATH) needs CAP_DAC_READ_SEARCH; the /proc link of the descriptor
        // works for everyone.
        let proc = format!("/proc/self/fd/{}", file.as_raw_fd());
        match linkat(CWD, proc.as_str(), CWD, path, AtFlags::SYMLINK_FOLLOW) {
            Ok(()) => return Ok(true),
            Err(Errno::EXIST) => {}
            // No /proc: a named temporary file instead.
            Err(Errno::NOENT) if !Path::new("/proc/self/fd").is_dir() => return Ok(false),
            Err(e) => return Err(e.into()),
        }
        // The target exists: link under a fresh name beside it and rename over it.
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        for attempt in 0u32..1000 {
            let tmp = dir.join(format!(
                ".{}.hantun-{}-{attempt}.tmp",
                name.as_deref().unwrap_or("out"),
                std::process::id()
            ));
            match linkat(CWD, proc.as_str(), CWD, &tmp, AtFlags::SYMLINK_FOLLOW) {
                Ok(()) => {
                    return match std::fs::rename(&tmp, path) {
                        Ok(()) => Ok(true),
                        Err(e) => {
                            let _ = std::fs::remove_file(&tmp);
                            Err(e)
                        }
                    };
                }
                Err(Errno::EXIST) => continue,
                Err(e) => return Err(e.into()),
            }
        }
        Err(io::Error::new(
            io::ErrorKind::AlreadyExists,
            "no free temporary name beside the output",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::{read_bytes, Format};
    use crate::schema::{InputSummary, Loop, FORMAT};

    /// An octahedron and a loops file of two handles (one of two walks) and a tunnel.
    fn sample() -> (Vec<[f64; 3]>, Vec<[u32; 3]>, LoopsFile) {
        let positions = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.5, 0.0],
            [0.0, -1.5, 0.0],
            [0.0, 0.0, 0.25],
            [0.0, 0.0, -0.25],
        ];
        let triangles = vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        let lp = |cycles: Vec<Vec<u32>>| Loop {
            component: 0,
            cycles,
            length: 1.0,
            simple: true,
        };
        let file = LoopsFile {
            format: FORMAT,
            input: InputSummary {
                path: "octa.ply".into(),
                vertices: 6,
                faces: 8,
            },
            direction: [0.0, 0.0, 1.0],
            components: Vec::new(),
            handles: vec![
                lp(vec![vec![0, 2, 1, 3]]),
                lp(vec![vec![0, 4, 1], vec![2, 5, 3]]),
            ],
            tunnels: vec![lp(vec![vec![4, 2, 5]])],
            warnings: Vec::new(),
            holes: Vec::new(),
            stats: None,
        };
        (positions, triangles, file)
    }

    #[test]
    fn obj_lists_each_walk_edge_once_under_its_loop() {
        let (positions, _, file) = sample();
        let obj = file.to_obj(&positions);
        // The vertices read back by the OBJ reader, exactly.
        let mesh = read_bytes(obj.as_bytes(), "l.obj".as_ref(), Some(Format::Obj)).unwrap();
        assert_eq!(mesh.positions.to_vec(), positions);
        // The objects and their line elements, 1-based, written out by hand.
        let lines: Vec<&str> = obj
            .lines()
            .filter(|l| l.starts_with("o ") || l.starts_with("l "))
            .collect();
        let expected = [
            "o handle_0",
            "l 1 3",
            "l 3 2",
            "l 2 4",
            "l 4 1",
            "o handle_1",
            "l 1 5",
            "l 5 2",
            "l 2 1",
            "l 3 6",
            "l 6 4",
            "l 4 3",
            "o tunnel_0",
            "l 5 3",
            "l 3 6",
            "l 6 5",
        ];
        assert_eq!(lines, expected);
    }

    #[test]
    fn ply_reads_back_as_the_mesh_with_its_loop_edges_counted() {
        let (positions, triangles, file) = sample();
        let ply = file.to_ply(&positions, &triangles);
        // The PLY reader skips the edge elements and gives back the surface.
        let mesh = read_bytes(&ply, "l.ply".as_ref(), Some(Format::Ply)).unwrap();
        assert_eq!(mesh.positions.to_vec(), positions);
        assert_eq!(mesh.triangles.to_vec(), triangles);
        let text = String::from_utf8_lossy(&ply);
        assert!(text.contains("element edge 13\n"), "{text}");
        assert!(text.contains("element loop_edge 13\n"));
    }

    #[test]
    fn vtk_has_a_line_cell_per_loop_edge_and_its_data() {
        let (positions, _, file) = sample();
        let bytes = file.to_vtk(&positions).unwrap();
        let vtk = String::from_utf8_lossy(&bytes);
        assert!(vtk.contains("\nPOINTS 6 double\n"), "{vtk}");
        // Thirteen edges (4 + 3 + 3 + 3), each a cell of 2 points: 3 numbers a cell.
        assert!(vtk.contains("\nCELLS 13 39\n"), "{vtk}");
        assert!(vtk.contains("\nCELL_TYPES 13\n"), "{vtk}");
        assert!(vtk.contains("\nCELL_DATA 13\n"), "{vtk}");
    }
}
