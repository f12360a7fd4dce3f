//! Modules of the integration test binary.

mod cli;
mod gen_shapes;
mod linking;
mod manifest;
mod ply_formats;
mod util;
