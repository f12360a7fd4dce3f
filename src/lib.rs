//! # hantun: handle and tunnel loops of closed triangle surfaces
//!
//! hantun finds the short loops that ring each handle of a solid (a mug's handle) and each
//! tunnel through it (the hole the handle makes), by the method of Dey, Fan and Wang, "An
//! Efficient Computation of Handle and Tunnel Loops via Reeb Graphs" (SIGGRAPH 2013). It is
//! built to stream: meshes are memory-mapped, vertices are consumed in height order by a
//! sweep that keeps only the current level set, and large arrays live on disk.
//!
//! ## The pipeline
//! Data flows one way through one module per stage ([`pipeline::find_loops`] runs them all,
//! each closed component in parallel):
//!
//! 1. [`input`]: read PLY (ASCII and binary), OFF, OBJ and STL, each optionally
//!    gzip-compressed, from a memory map, into a [`Mesh`].
//! 2. [`topology`]: edges, components, boundary, manifoldness, orientation, genus
//!    (`hantun info`); each closed component becomes an oriented surface with its vertices
//!    renumbered in height order.
//! 3. [`reeb`]: the sweep of the level sets in height order that builds the Reeb graph
//!    (the paper's Step 1).
//! 4. [`loops`]: a cycle basis of the Reeb graph, lifted to loops on the surface and their
//!    dual contours (Steps 2 and 3); handles and tunnels as the kernels of the linking
//!    forms (Step 5).
//! 5. [`linking`]: linking numbers of the loops with pushed-off copies, intersection
//!    numbers, linear algebra over Z2 (Step 4 and Step 5's matrices).
//! 6. [`tighten`]: shortest-path trees and homology classes (tree-cotree annotations on the
//!    rotation system) that make the loops short (Step 6, the paper's Algorithm 2).
//! 7. [`pipeline`] maps the loops back to input vertex ids into a [`schema::LoopsFile`], the
//!    `hantun-loops/1` document ([`schema`]: its types, JSON, and reading it back);
//!    [`output`] writes its OBJ and PLY views, and every file atomically.
//!
//! [`run`] is `hantun loops` as library calls: one [`run::Options`] with every policy of the
//! command line (holes, weld, self-intersections, memory budget, work directory, threads,
//! tightening), and the steps around the pipeline (reading, welding, the self-intersection
//! check, the warnings), so that every caller writes the document the command line writes.
//!
//! Every array of the mesh's size lives in a [`storage::Store`]: on the heap within a
//! memory budget, beyond it in memory-mapped spill files, so that a mesh larger than memory
//! runs through the same code.
//!
//! Beside the pipeline:
//! - [`annotation`]: the Z2 homology class of every edge (tree-cotree), so that the class of
//!   any cycle is a XOR of bit vectors; used by the checker.
//! - [`verify`]: `hantun verify`, a checker of loops files that shares no code with the
//!   sweep or the pipeline's linking numbers: its own basis of H1, orientation, push-offs
//!   and exact linking numbers, each checked against intersection numbers.
//! - [`render`]: `hantun render`, pictures of the loops on the shaded mesh, drawn on the CPU.
//! - `geometry` (crate-private): the 3-vector helpers of `linking`, `verify` and `render`.
//! - [`progress`]: the phases of a run and the observer that reports them.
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
mod geometry;
pub mod input;
pub mod linking;
pub mod loops;
pub mod mesh;
pub mod output;
pub mod pipeline;
pub mod progress;
pub mod reeb;
pub mod render;
pub mod run;
pub mod schema;
#[allow(unsafe_code)]
pub mod storage;
pub mod tighten;
pub mod topology;
pub mod verify;

pub use error::{Error, Result};
pub use mesh::{CompactMesh, Mesh};
