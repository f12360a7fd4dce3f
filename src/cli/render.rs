//! `hantun render MESH LOOPS.json -o view.png`: a picture of the loops on the mesh.

use std::path::PathBuf;

use hantun::render::{Axis, RenderOptions};
use hantun::schema::ParsedLoops;
use hantun::{input, Error};

use super::Failure;

/// Parses `WxH` (e.g. `1200x400`).
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected `WIDTHxHEIGHT` (e.g. 1200x400), got `{s}`"))?;
    let side = |t: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{t}` is not a whole number of pixels"))
    };
    Ok((side(w)?, side(h)?))
}

fn parse_axis(s: &str) -> Result<Axis, String> {
    match s {
        "x" | "X" => Ok(Axis::X),
        "y" | "Y" => Ok(Axis::Y),
        "z" | "Z" => Ok(Axis::Z),
        _ => Err(format!("expected x, y or z, got `{s}`")),
    }
}

/// Options of `hantun render`.
#[derive(clap::Args)]
#[command(after_help = "Exit codes: 0 written, 2 bad input or options, 1 internal failure.")]
pub struct RenderArgs {
    /// The mesh (PLY or OFF); `-` reads standard input.
    pub mesh: PathBuf,
    /// The loops file (JSON, `hantun-loops/1`, as `hantun loops` writes it); `-` reads
    /// standard input.
    pub loops: PathBuf,
    /// The picture to write (PNG); `-` writes to standard output.
    #[arg(short = 'o', long = "output", value_name = "VIEW.png")]
    pub output: PathBuf,
    /// Image size in pixels, `WIDTHxHEIGHT`.
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "1200x400")]
    pub size: (u32, u32),
    /// Views around the up axis, tiled in the image.
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub views: u32,
    /// The axis the views circle, `x`, `y` or `z` (default: `y`, or the thin axis of a flat
    /// mesh, one whose bounding box's smallest side is under a third of its largest).
    #[arg(long, value_name = "AXIS", value_parser = parse_axis)]
    pub up: Option<Axis>,
    /// Height of the cameras above the horizontal plane, in degrees.
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 30.0,
        allow_hyphen_values = true
    )]
    pub elevation: f64,
    /// Leave out the legend (counts of handles and tunnels, genus).
    #[arg(long)]
    pub no_legend: bool,
}

/// Runs `hantun render`.
pub fn run(args: RenderArgs) -> Result<(), Failure> {
    let options = RenderOptions {
        width: args.size.0,
        height: args.size.1,
        views: args.views,
        up: args.up,
        elevation: args.elevation,
        legend: !args.no_legend,
    };
    options.validate()?;
    if args.mesh.as_os_str() == "-" && args.loops.as_os_str() == "-" {
        return Err(Failure::Lib(Error::Options(
            "the mesh and the loops cannot both be read from standard input".into(),
        )));
    }
    for input in [&args.mesh, &args.loops] {
        if super::same_file(&args.output, input) {
            return Err(Failure::Lib(Error::Options(format!(
                "the output {} is an input; refusing to overwrite it",
                args.output.display()
            ))));
        }
    }
    let mesh = input::read_mesh(&args.mesh)?;
    input::require_faces(
        &args.mesh,
        mesh.vertex_count(),
        mesh.triangles.len(),
        mesh.polygons,
    )?;
    let loops = ParsedLoops::read(&args.loops)?;
    hantun::render::render_to_file(&mesh, &loops, &options, &args.output)?;
    Ok(())
}
