//! Storage of large arrays: memory maps of input files and of spill files.
//!
//! The design card asks for meshes larger than memory. Input files are never copied onto the
//! heap: the readers decode straight from a read-only memory map ([`Bytes`]). Every array
//! that grows with the mesh is an [`Array`] from a [`Store`], which keeps it on the heap while
//! the memory budget allows and otherwise in a mapped spill file of fixed-width records
//! ([`mod@array`]). [`budget`] parses sizes and picks the default budget.

pub mod array;
pub mod budget;
pub mod mmap;
pub mod sort;

pub use array::{Array, Store, StoreStats};
pub use mmap::Bytes;
