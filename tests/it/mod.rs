//! Modules of the integration test binary.

mod cli;
mod manifest;
mod ply_formats;
mod util;
