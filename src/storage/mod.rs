//! Storage of large arrays: memory maps of input files (and, later, of spill files).
//!
//! The design card asks for meshes larger than memory. The first step is to never copy an
//! input file onto the heap: the readers decode straight from a read-only memory map, and the
//! kernel pages the file in and out as the decoder walks it.

pub mod mmap;

pub use mmap::Bytes;
