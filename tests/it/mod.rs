//! Modules of the integration test binary.

mod cli;
mod gen_shapes;
mod lift;
mod manifest;
mod ply_formats;
mod reeb;
mod util;
mod verify;
