//! The loops file, `hantun-loops/1` (JSON): its format tag, the document the pipeline
//! writes ([`LoopsFile`]), what readers take from it ([`ParsedLoops`]: `hantun verify` and
//! `hantun render`), and the families' colors. Every reader and writer of the format goes
//! through this module; the views of a result (OBJ, PLY) and atomic writes are in
//! [`crate::output`].
//!
//! The JSON is what pipelines read (`../shared/notes/loops-format.md`): vertex indices are
//! 0-based input ids; a loop of one piece is `"vertices"`, one of several pieces
//! `"cycles"`. Every number is computed without parallel reductions and printed by serde_json
//! (shortest round-trip form), so the same input and options give a byte-identical file at
//! any thread count.
//!
//! Reading takes only what a check or a picture needs: the `handles` and `tunnels` lists,
//! each loop's `component` and its `vertices` (one closed walk) or `cycles` (several), and
//! the optional `components` list with each component's claimed `genus`. Other keys are
//! ignored, and `format`, when present, must be [`FORMAT`]. Whether the vertices exist and
//! form closed walks on a mesh is for the reader to check ([`crate::verify::verify`]).

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The format tag of the loops file.
pub const FORMAT: &str = "hantun-loops/1";

// ---------------------------------------------------------------------------------------
// The two families and their colors.

/// The two families of loops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Family {
    /// Loops of the `handles` list.
    Handle,
    /// Loops of the `tunnels` list.
    Tunnel,
}

impl Family {
    /// The key of the family's list in the file: `handles` or `tunnels`.
    pub fn key(self) -> &'static str {
        match self {
            Family::Handle => "handles",
            Family::Tunnel => "tunnels",
        }
    }
}

/// The color of handle loops, in the PLY view and in pictures: orange (Okabe-Ito).
pub const HANDLE_COLOR: [u8; 3] = [230, 159, 0];
/// The color of tunnel loops, in the PLY view and in pictures: blue (Okabe-Ito).
pub const TUNNEL_COLOR: [u8; 3] = [0, 114, 178];

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Family::Handle => "handle",
            Family::Tunnel => "tunnel",
        })
    }
}

// ---------------------------------------------------------------------------------------
// The document, as the pipeline writes it.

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
}

// ---------------------------------------------------------------------------------------
// The document, as readers take it.

/// One loop of the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoopSpec {
    /// Its list.
    pub family: Family,
    /// Its 0-based position in that list.
    pub index: usize,
    /// The component it claims to lie on.
    pub component: u64,
    /// Its closed walks (one for `vertices`), as vertex indices of the input file.
    pub cycles: Vec<Vec<u32>>,
}

impl LoopSpec {
    /// The loop's name in messages: `handles[3]`.
    pub fn name(&self) -> String {
        format!("{}[{}]", self.family.key(), self.index)
    }

    /// Walk `i`'s name in messages: the loop's name, with ` cycle i` for a loop of
    /// several walks.
    pub fn cycle_name(&self, i: usize) -> String {
        if self.cycles.len() > 1 {
            format!("{} cycle {i}", self.name())
        } else {
            self.name()
        }
    }
}

/// A loops file as a reader takes it: the families' walks and the components' genera.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParsedLoops {
    /// The file as the user named it, for messages.
    pub path: PathBuf,
    /// `(component, genus)` pairs of the `components` list, when it is present.
    pub components: Option<Vec<(u64, u64)>>,
    /// The handles, then the tunnels, each in file order.
    pub loops: Vec<LoopSpec>,
}

impl ParsedLoops {
    /// The file as compact JSON: `format`, `components` (when known) and the two lists,
    /// each loop with `vertices` for one walk or `cycles` for several. It is what
    /// [`ParsedLoops::parse`] reads back; the pipeline's other keys (`input`, `direction`,
    /// `length`) are left out. The same value gives the same bytes.
    pub fn to_json(&self) -> String {
        let list = |family: Family| -> Vec<serde_json::Value> {
            self.loops
                .iter()
                .filter(|l| l.family == family)
                .map(|l| {
                    if l.cycles.len() == 1 {
                        serde_json::json!({"component": l.component, "vertices": l.cycles[0]})
                    } else {
                        serde_json::json!({"component": l.component, "cycles": l.cycles})
                    }
                })
                .collect()
        };
        let mut v = serde_json::json!({
            "format": FORMAT,
            "handles": list(Family::Handle),
            "tunnels": list(Family::Tunnel),
        });
        if let Some(c) = &self.components {
            v["components"] = c
                .iter()
                .map(|&(component, genus)| serde_json::json!({"component": component, "genus": genus}))
                .collect();
        }
        v.to_string()
    }
}

#[derive(Deserialize)]
struct RawFile {
    format: Option<String>,
    components: Option<Vec<RawComponent>>,
    handles: Vec<RawLoop>,
    tunnels: Vec<RawLoop>,
}

#[derive(Deserialize)]
struct RawComponent {
    component: u64,
    genus: u64,
}

#[derive(Deserialize)]
struct RawLoop {
    component: u64,
    vertices: Option<Vec<u64>>,
    cycles: Option<Vec<Vec<u64>>>,
}

impl ParsedLoops {
    /// Reads and parses the loops file `path` (`-` for standard input).
    ///
    /// # Errors
    /// [`Error::Open`] when it cannot be read, [`Error::Loops`] when it is not a loops file.
    pub fn read(path: &Path) -> Result<ParsedLoops> {
        let bytes = if path.as_os_str() == "-" {
            let mut v = Vec::new();
            std::io::Read::read_to_end(&mut std::io::stdin().lock(), &mut v).map_err(|e| {
                Error::Open {
                    path: path.into(),
                    source: e,
                }
            })?;
            v
        } else {
            std::fs::read(path).map_err(|e| Error::Open {
                path: path.into(),
                source: e,
            })?
        };
        ParsedLoops::parse(&bytes, path)
    }

    /// Parses a loops file; `path` names it in messages.
    ///
    /// # Errors
    /// [`Error::Loops`] for malformed JSON (with its line and column), a missing list, a
    /// `format` other than `hantun-loops/1`, or a loop with neither or both of `vertices`
    /// and `cycles`, with an empty walk, or with a vertex index beyond `u32`.
    pub fn parse(bytes: &[u8], path: &Path) -> Result<ParsedLoops> {
        let bad = |what: String| Error::Loops {
            path: path.into(),
            what,
        };
        let raw: RawFile = serde_json::from_slice(bytes)
            .map_err(|e| bad(format!("not a loops file ({FORMAT}): {e}")))?;
        if let Some(f) = &raw.format {
            if f != FORMAT {
                return Err(bad(format!(
                    "format {f:?} is not supported (expected {FORMAT:?})"
                )));
            }
        }
        let mut loops = Vec::with_capacity(raw.handles.len() + raw.tunnels.len());
        for (family, list) in [(Family::Handle, raw.handles), (Family::Tunnel, raw.tunnels)] {
            for (index, l) in list.into_iter().enumerate() {
                let name = format!("{}[{index}]", family.key());
                let walks = match (l.vertices, l.cycles) {
                    (Some(v), None) => vec![v],
                    (None, Some(c)) => c,
                    (Some(_), Some(_)) => {
                        return Err(bad(format!(
                            "{name}: has both `vertices` and `cycles` (give one)"
                        )))
                    }
                    (None, None) => {
                        return Err(bad(format!("{name}: has neither `vertices` nor `cycles`")))
                    }
                };
                if walks.is_empty() {
                    return Err(bad(format!("{name}: `cycles` is empty")));
                }
                let multi = walks.len() > 1;
                let mut cycles = Vec::with_capacity(walks.len());
                for (c, w) in walks.into_iter().enumerate() {
                    let at = if multi {
                        format!("{name} cycle {c}")
                    } else {
                        name.clone()
                    };
                    if w.is_empty() {
                        return Err(bad(format!("{at}: the walk is empty")));
                    }
                    let ids = w
                        .iter()
                        .map(|&v| {
                            u32::try_from(v)
                                .map_err(|_| bad(format!("{at}: vertex {v} is out of range")))
                        })
                        .collect::<Result<Vec<u32>>>()?;
                    cycles.push(ids);
                }
                loops.push(LoopSpec {
                    family,
                    index,
                    component: l.component,
                    cycles,
                });
            }
        }
        Ok(ParsedLoops {
            path: path.into(),
            components: raw
                .components
                .map(|c| c.into_iter().map(|c| (c.component, c.genus)).collect()),
            loops,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<ParsedLoops> {
        ParsedLoops::parse(s.as_bytes(), Path::new("l.json"))
    }

    #[test]
    fn reads_both_forms_and_ignores_extra_keys() {
        let f = parse(
            r#"{"format": "hantun-loops/1", "direction": [0, 0, 1],
                "components": [{"component": 0, "genus": 1, "faces": 8}],
                "handles": [{"component": 0, "vertices": [1, 2, 3], "length": 1.5}],
                "tunnels": [{"component": 0, "cycles": [[4, 5], [6, 7, 8]]}]}"#,
        )
        .unwrap();
        assert_eq!(f.components, Some(vec![(0, 1)]));
        assert_eq!(f.loops.len(), 2);
        assert_eq!(f.loops[0].name(), "handles[0]");
        assert_eq!(f.loops[0].cycles, vec![vec![1, 2, 3]]);
        assert_eq!(f.loops[1].family, Family::Tunnel);
        assert_eq!(f.loops[1].cycles, vec![vec![4, 5], vec![6, 7, 8]]);
        // No format and no components: still a loops file.
        let f = parse(r#"{"handles": [], "tunnels": []}"#).unwrap();
        assert!(f.loops.is_empty() && f.components.is_none());
    }

    #[test]
    fn writes_what_it_reads() {
        let f = parse(
            r#"{"components": [{"component": 0, "genus": 2}],
                "handles": [{"component": 0, "vertices": [1, 2, 3]}, {"component": 0, "cycles": [[1, 2], [3, 4]]}],
                "tunnels": [{"component": 0, "vertices": [4, 5, 6]}]}"#,
        )
        .unwrap();
        let again = parse(&f.to_json()).unwrap();
        assert_eq!(again, f);
        assert!(f.to_json().starts_with('{') && f.to_json().contains(FORMAT));
    }

    #[test]
    fn errors_name_the_loop() {
        let msg = |s: &str| parse(s).unwrap_err().to_string();
        assert!(msg("{").contains("line 1"), "{}", msg("{"));
        assert!(msg(r#"{"handles": []}"#).contains("tunnels"));
        assert!(msg(r#"{"format": "x/2", "handles": [], "tunnels": []}"#).contains("x/2"));
        let m = msg(r#"{"handles": [], "tunnels": [{"component": 0}]}"#);
        assert!(m.contains("tunnels[0]") && m.contains("neither"), "{m}");
        let m = msg(
            r#"{"handles": [{"component": 0, "vertices": [1], "cycles": [[1]]}], "tunnels": []}"#,
        );
        assert!(m.contains("handles[0]") && m.contains("both"), "{m}");
        let m = msg(r#"{"handles": [{"component": 0, "vertices": [-1]}], "tunnels": []}"#);
        assert!(m.contains("l.json"), "{m}");
        let m = msg(r#"{"handles": [{"component": 0, "vertices": [5000000000]}], "tunnels": []}"#);
        assert!(m.contains("handles[0]") && m.contains("5000000000"), "{m}");
        let m = msg(r#"{"handles": [{"component": 0, "cycles": [[1, 2], []]}], "tunnels": []}"#);
        assert!(
            m.contains("handles[0] cycle 1") && m.contains("empty"),
            "{m}"
        );
    }
}
