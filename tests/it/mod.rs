//! Modules of the integration test binary.

mod bounded;
mod bounded_check;
mod cli;
mod corpus;
mod faults;
mod gen_shapes;
mod holes;
mod intersect;
mod lift;
mod linking;
mod loops;
mod manifest;
mod ply_formats;
mod reeb;
mod render;
mod shuffle;
mod tighten;
mod util;
mod verify;
mod views;
