//! Linking numbers of loops on the surface with pushed-off copies of each other, over Z2.
//!
//! This first part is the linear algebra over Z2 ([`z2`]) that every use of the linking
//! forms needs.

pub mod z2;

pub use z2::{BitMatrix, BitVec};
