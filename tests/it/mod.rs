//! Modules of the integration test binary.

mod bounded;
mod cli;
mod gen_shapes;
mod lift;
mod linking;
mod loops;
mod manifest;
mod ply_formats;
mod reeb;
mod render;
mod tighten;
mod util;
mod verify;
