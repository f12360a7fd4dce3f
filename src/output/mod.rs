//! Output: the loops file (JSON, `hantun-loops/1`) and its views (OBJ polylines, PLY with
//! colored edges).
//!
//! The JSON is what pipelines read (`../shared/notes/loops-format.md`): vertex indices are
//! 0-based input ids; a loop of one piece is `"vertices"`, one of several pieces
//! `"cycles"`. Every number is computed without parallel reductions and printed by serde_json
//! (shortest round-trip form), so the same input and options give a byte-identical file at
//! any thread count. Files are written to a temporary file beside the target and renamed,
//! so that a reader never sees half a file and an error leaves the target untouched.

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};

/// One handle or tunnel loop, in input vertex ids.
#[derive(Debug, Clone, PartialEq)]
pub struct Loop {
    /// The component it belongs to.
    pub component: u32,
    /// Its closed walks (usually one); each lists input vertex ids, first not repeated.
    pub cycles: Vec<Vec<u32>>,
    /// Euclidean length in input units.
    pub length: f64,
    /// Whether it is one closed walk that visits no vertex twice.
    pub simple: bool,
}

impl Serialize for Loop {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(4))?;
        m.serialize_entry("component", &self.component)?;
        if self.cycles.len() == 1 {
            m.serialize_entry("vertices", &self.cycles[0])?;
        } else {
            m.serialize_entry("cycles", &self.cycles)?;
        }
        m.serialize_entry("length", &self.length)?;
        m.serialize_entry("simple", &self.simple)?;
        m.end()
    }
}

/// What the loop computation did on one component.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComponentReport {
    /// 0-based, numbered as by [`crate::topology::components`].
    pub component: u32,
    /// The component's genus.
    pub genus: u32,
    /// Its vertices.
    pub vertices: u64,
    /// Its triangles.
    pub faces: u64,
    /// Faces that were flipped to orient the component consistently.
    pub reoriented_faces: u64,
    /// Nodes of the Reeb graph.
    pub reeb_nodes: u64,
    /// Arcs of the Reeb graph.
    pub reeb_arcs: u64,
    /// The largest level set the sweep held, in crossed edges.
    pub max_level_set: u64,
    /// Rounds of tightening run (the larger of the two families); 0 without tightening.
    pub tighten_rounds: u32,
}

/// The input as the loops file records it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputSummary {
    /// The path as given.
    pub path: String,
    /// Vertices in the file.
    pub vertices: u64,
    /// Triangles (after fan triangulation).
    pub faces: u64,
}

/// The result of `hantun loops`: the `hantun-loops/1` document.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoopsFile {
    /// Always `"hantun-loops/1"`.
    pub format: &'static str,
    /// The input.
    pub input: InputSummary,
    /// The height direction of the Reeb graph (unit length).
    pub direction: [f64; 3],
    /// Every component, in component order.
    pub components: Vec<ComponentReport>,
    /// Handle loops: `genus` per component, in component order.
    pub handles: Vec<Loop>,
    /// Tunnel loops: `genus` per component, in component order.
    pub tunnels: Vec<Loop>,
    /// Things the user should know (re-oriented faces, dropped degenerate faces).
    pub warnings: Vec<String>,
    /// The input's holes (boundary loops), each sealed for the computation; absent for a
    /// closed mesh.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub holes: Vec<HoleReport>,
    /// Time and memory of the run (`hantun loops --stats` only: it is not deterministic).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stats: Option<RunStats>,
}

/// One hole of the input: a boundary loop, sealed by a cone over its centroid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HoleReport {
    /// The component whose boundary it is.
    pub component: u32,
    /// The number of edges (and vertices) of its rim.
    pub boundary_edges: u64,
    /// The rim's Euclidean length.
    pub length: f64,
    /// Whether it was sealed for the computation (always, with `--holes seal`).
    pub sealed: bool,
}

/// Time and memory of a run, per phase.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunStats {
    /// Worker threads.
    pub threads: usize,
    /// The memory budget in bytes (`None`: unbounded).
    pub memory_budget: Option<u64>,
    /// Wall time of the whole run, seconds.
    pub seconds: f64,
    /// Peak resident memory of the process (`VmHWM`), bytes.
    pub peak_resident: u64,
    /// Peak anonymous resident memory (sampled `RssAnon`), bytes: what the budget bounds.
    pub peak_anonymous: u64,
    /// The most bytes of large arrays on the heap at once.
    pub heap_arrays_peak: u64,
    /// Bytes of large arrays written to spill files, in all.
    pub spilled: u64,
    /// The most bytes in spill files at once.
    pub spilled_peak: u64,
    /// Each phase, in order.
    pub phases: Vec<PhaseStats>,
}

/// Time and memory of one phase.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhaseStats {
    /// Its name ([`crate::progress::Phase::name`]).
    pub phase: &'static str,
    /// Wall time, seconds.
    pub seconds: f64,
    /// Peak resident memory during the phase (sampled), bytes.
    pub peak_resident: u64,
    /// Peak anonymous resident memory during the phase (sampled), bytes.
    pub peak_anonymous: u64,
}

/// The format tag of the loops file.
pub const FORMAT: &str = "hantun-loops/1";

impl LoopsFile {
    /// The JSON text, pretty-printed, with a final newline.
    ///
    /// # Example
    /// ```
    /// let shape = hantun_gen::torus(&hantun_gen::TorusParams::default());
    /// let mesh = hantun::Mesh { positions: shape.positions.into(), triangles: shape.faces.into(), polygons: 0 };
    /// let loops = hantun::pipeline::find_loops(&mesh, "torus.ply".as_ref(), &Default::default())?;
    /// let v: serde_json::Value = serde_json::from_str(&loops.to_json()?).unwrap();
    /// assert_eq!(v["format"], "hantun-loops/1");
    /// assert_eq!(v["components"][0]["genus"], 1);
    /// let handle = v["handles"][0]["vertices"].as_array().unwrap();
    /// assert!(handle.len() >= 3);
    /// // The OBJ view: one `l a b` line per loop edge, 1-based.
    /// let obj = loops.to_obj(&mesh.positions);
    /// let edges = obj.lines().filter(|l| l.starts_with("l ")).count();
    /// assert_eq!(edges, handle.len() + v["tunnels"][0]["vertices"].as_array().unwrap().len());
    /// # Ok::<(), hantun::Error>(())
    /// ```
    pub fn to_json(&self) -> Result<String> {
        let mut s = serde_json::to_string_pretty(self)
            .map_err(|e| Error::Internal(format!("JSON encoding: {e}")))?;
        s.push('\n');
        Ok(s)
    }

    /// The loops as an OBJ file over all input vertices: one `l a b` element per edge
    /// (MeshLab reads only the first segment of a longer `l` line), grouped per loop.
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
                s.push_str(&format!("g {family}_{i}\n"));
                for c in &l.cycles {
                    for k in 0..c.len() {
                        s.push_str(&format!("l {} {}\n", c[k] + 1, c[(k + 1) % c.len()] + 1));
                    }
                }
            }
        }
        s
    }
}

impl LoopsFile {
    /// The mesh and its loops as a binary little-endian PLY file that MeshLab and Blender
    /// show: the input vertices (`float x, y, z`), the triangles (`list uchar int
    /// vertex_indices`), and one `edge` element (`int vertex1, vertex2; uchar red, green,
    /// blue`) per loop edge (indices are `uint` beyond 2^31 - 1 vertices), handles in [`crate::render::HANDLE_COLOR`] and tunnels in
    /// [`crate::render::TUNNEL_COLOR`], handles first, each loop's walks in order.
    ///
    /// # Example
    /// ```
    /// let shape = hantun_gen::torus(&hantun_gen::TorusParams::default());
    /// let mesh = hantun::Mesh { positions: shape.positions.into(), triangles: shape.faces.into(), polygons: 0 };
    /// let loops = hantun::pipeline::find_loops(&mesh, "torus.ply".as_ref(), &Default::default())?;
    /// let ply = loops.to_ply(&mesh.positions, &mesh.triangles);
    /// let text = String::from_utf8_lossy(&ply[..400]);
    /// let edges: usize = loops.handles.iter().chain(&loops.tunnels)
    ///     .flat_map(|l| &l.cycles).map(|c| c.len()).sum();
    /// assert!(text.contains(&format!("element edge {edges}\n")));
    /// # Ok::<(), hantun::Error>(())
    /// ```
    pub fn to_ply(&self, positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<u8> {
        let edges: usize = self
            .handles
            .iter()
            .chain(&self.tunnels)
            .flat_map(|l| &l.cycles)
            .map(Vec::len)
            .sum();
        let index = if positions.len() <= i32::MAX as usize {
            "int"
        } else {
            "uint"
        };
        let header = format!(
            "ply\nformat binary_little_endian 1.0\ncomment hantun loops: handles and tunnels as colored edges\n\
             element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
             element face {}\nproperty list uchar {index} vertex_indices\n\
             element edge {edges}\nproperty {index} vertex1\nproperty {index} vertex2\n\
             property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
            positions.len(),
            triangles.len()
        );
        let mut out = Vec::with_capacity(
            header.len() + positions.len() * 12 + triangles.len() * 13 + edges * 11,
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
        for (color, loops) in [
            (crate::render::HANDLE_COLOR, &self.handles),
            (crate::render::TUNNEL_COLOR, &self.tunnels),
        ] {
            for c in loops.iter().flat_map(|l| &l.cycles) {
                for k in 0..c.len() {
                    out.extend_from_slice(&c[k].to_le_bytes());
                    out.extend_from_slice(&c[(k + 1) % c.len()].to_le_bytes());
                    out.extend_from_slice(&color);
                }
            }
        }
        out
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, flushed,
/// then renamed over the target. `-` writes to standard output.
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
