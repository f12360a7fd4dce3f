//! The loops file (`hantun-loops/1`, JSON) as the checker reads it.
//!
//! Only what the check needs is read: the `handles` and `tunnels` lists, each loop's
//! `component` and its `vertices` (one closed walk) or `cycles` (several), and the optional
//! `components` list with each component's claimed `genus`. Other keys are ignored. Whether
//! the vertices exist and form closed walks on the mesh is checked against the mesh, by
//! [`super::verify`].

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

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

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Family::Handle => "handle",
            Family::Tunnel => "tunnel",
        })
    }
}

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

/// A parsed loops file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoopsFile {
    /// The file as the user named it, for messages.
    pub path: PathBuf,
    /// `(component, genus)` pairs of the `components` list, when it is present.
    pub components: Option<Vec<(u64, u64)>>,
    /// The handles, then the tunnels, each in file order.
    pub loops: Vec<LoopSpec>,
}

impl LoopsFile {
    /// The file as compact JSON: `format`, `components` (when known) and the two lists,
    /// each loop with `vertices` for one walk or `cycles` for several. It is what
    /// [`LoopsFile::parse`] reads back; the pipeline's other keys (`input`, `direction`,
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

/// The format tag this reader understands.
pub const FORMAT: &str = "hantun-loops/1";

impl LoopsFile {
    /// Reads and parses the loops file `path` (`-` for standard input).
    ///
    /// # Errors
    /// [`Error::Open`] when it cannot be read, [`Error::Loops`] when it is not a loops file.
    pub fn read(path: &Path) -> Result<LoopsFile> {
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
        LoopsFile::parse(&bytes, path)
    }

    /// Parses a loops file; `path` names it in messages.
    ///
    /// # Errors
    /// [`Error::Loops`] for malformed JSON (with its line and column), a missing list, a
    /// `format` other than `hantun-loops/1`, or a loop with neither or both of `vertices`
    /// and `cycles`, with an empty walk, or with a vertex index beyond `u32`.
    pub fn parse(bytes: &[u8], path: &Path) -> Result<LoopsFile> {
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
        Ok(LoopsFile {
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

    fn parse(s: &str) -> Result<LoopsFile> {
        LoopsFile::parse(s.as_bytes(), Path::new("l.json"))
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
