//! # hantun: handle and tunnel loops of closed triangle surfaces
//!
//! hantun finds the short loops that ring each handle of a solid (a mug's handle) and each
//! tunnel through it (the hole the handle makes), by the method of Dey, Fan and Wang, "An
//! Efficient Computation of Handle and Tunnel Loops via Reeb Graphs" (SIGGRAPH 2013). It is
//! built to stream: meshes are memory-mapped, vertices are consumed in height order by a
//! sweep that keeps only the current level set, and large arrays live on disk.
//!
//! ## The pipeline
//! Data flows one way through one module per stage:
//!
//! 1. [`input`]: read PLY (ASCII and binary) and OFF, from a memory map.
//! 2. [`topology`]: edges, components, boundary, manifoldness, orientation, genus.
//! 3. [`linking`]: linking numbers of loops with pushed-off copies (handle or tunnel?), and
//!    linear algebra over Z2.
//!
//! The Reeb graph sweep, the loops, tightening, out-of-core storage and the loop outputs are
//! the next stages; [`storage`] already holds the memory map through which every file is
//! read.
//!
//! Beside the pipeline:
//! - [`annotation`]: the Z2 homology class of every edge (tree-cotree), so that the class of
//!   any cycle is a XOR of bit vectors; used by tightening and by the checker.
//! - [`verify`]: `hantun verify`, a checker of loops files that shares no code with the
//!   sweep or the pipeline's linking numbers: its own basis of H1, orientation, push-offs
//!   and exact linking numbers, each checked against intersection numbers.
//!
//! ## Memory maps
//! Input files are mapped read-only. A file must not be modified or truncated while hantun
//! reads it: that is the condition under which a map is sound, and it cannot be checked.
//!
//! ## Example
//! ```
//! use hantun::{input, topology};
//! let off = b"OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";
//! let mesh = input::read_bytes(off, "tetra.off".as_ref(), None)?;
//! let info = topology::analyze(&mesh);
//! assert_eq!((info.vertices, info.edges, info.faces), (4, 6, 4));
//! assert!(info.closed && info.consistently_oriented);
//! assert_eq!(info.genus, Some(0));
//! # Ok::<(), hantun::Error>(())
//! ```
#![deny(missing_docs)]
#![deny(unsafe_code)]

pub mod annotation;
pub mod error;
pub mod input;
pub mod linking;
pub mod loops;
pub mod mesh;
pub mod output;
pub mod pipeline;
pub mod progress;
pub mod reeb;
pub mod render;
#[allow(unsafe_code)]
pub mod storage;
pub mod tighten;
pub mod topology;
pub mod verify;

pub use error::{Error, Result};
pub use mesh::Mesh;
