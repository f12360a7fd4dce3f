//! `hantun-gen`: writes a generated test surface as PLY, and optionally its
//! core curves as JSON.
//!
//! Exit status: 0 on success, 2 for bad options or parameters, 1 for I/O
//! failures. Files are written atomically (temporary file in the target's
//! directory, then rename), so a reader never sees a half-written surface.
//! Plates and lattices are streamed ([`GridStream`]), never held in memory.

use clap::{Args, Parser, Subcommand};
use hantun_gen::{
    GridParams, GridStream, KnotParams, ParamError, Shape, TorusParams, VoxPlateParams,
};
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Generate closed test surfaces with known genus and core curves.
///
/// Every surface comes with `genus` interior core curves (inside the solid)
/// and `genus` exterior ones (outside), with Lk(interior[i], exterior[j]) =
/// δ_ij.
#[derive(Parser)]
#[command(
    name = "hantun-gen",
    version,
    after_help = "Examples:\n  \
        hantun-gen torus --nu 32 --nv 16 -o torus.ply --cores torus.json\n  \
        hantun-gen plate --dims 3,3 --rotate 1 --noise 0.1 -o plate.ply\n  \
        hantun-gen lattice --dims 4,4,4 --spacing 40 --thickness 20 -o 1m.ply     # 1.08M triangles\n  \
        hantun-gen lattice --dims 4,4,4 --spacing 180 --thickness 90 -o 22m.ply   # 21.9M triangles\n  \
        hantun-gen voxplate --k 5 --hole 4 --bar 2 --thickness 3 --jitter 0.02 -o vp.ply\n\n\
        Exit status: 0 success, 2 bad options or parameters, 1 I/O failure."
)]
struct Cli {
    #[command(subcommand)]
    shape: ShapeCmd,
}

#[derive(Subcommand)]
enum ShapeCmd {
    /// Torus of revolution about z (genus 1).
    Torus {
        /// Major radius (axis to core circle).
        #[arg(long, default_value_t = TorusParams::default().major)]
        major: f64,
        /// Minor radius (tube); must be below 0.8 * major.
        #[arg(long, default_value_t = TorusParams::default().minor)]
        minor: f64,
        /// Segments around the axis.
        #[arg(long, default_value_t = TorusParams::default().nu)]
        nu: u32,
        /// Segments around the tube.
        #[arg(long, default_value_t = TorusParams::default().nv)]
        nv: u32,
        #[command(flatten)]
        out: OutputArgs,
    },
    /// Tube around a trefoil knot (genus 1).
    Knot {
        /// Tube radius (at most 0.35).
        #[arg(long, default_value_t = KnotParams::default().radius)]
        radius: f64,
        /// Rings along the knot (at least 64).
        #[arg(long, default_value_t = KnotParams::default().segments)]
        segments: u32,
        /// Vertices per ring.
        #[arg(long, default_value_t = KnotParams::default().sides)]
        sides: u32,
        #[command(flatten)]
        out: OutputArgs,
    },
    /// Plate with A x B square holes (genus A*B; B = 1 is a chain).
    Plate {
        #[command(flatten)]
        grid: GridArgs,
        #[command(flatten)]
        out: OutputArgs,
    },
    /// A x B x C lattice of square beams (genus E - V + 1 of the grid graph).
    Lattice {
        #[command(flatten)]
        grid: GridArgs,
        #[command(flatten)]
        out: OutputArgs,
    },
    /// W x W x T voxel plate with K x K square holes (genus K^2), in voxel
    /// units, W = K*H + (K+1)*B.
    ///
    /// Its shortest handle is a bar's cross-section ring, 2(B + T) long, its
    /// shortest tunnel a hole's rim, 4H long; optimal bases total K^2 times
    /// these. They are printed and written to the cores JSON
    /// ("optimal_handle", "optimal_tunnel", "optimal_handle_total",
    /// "optimal_tunnel_total"), for the mesh before any jitter: jitter A
    /// changes them by a factor within 1 ± 3.95 A (about ± 8% at A = 0.02).
    Voxplate {
        /// Holes per side (genus K^2).
        #[arg(long, value_name = "K", default_value_t = VoxPlateParams::default().k)]
        k: u32,
        /// Hole side H, in voxels (at least 2).
        #[arg(long, value_name = "H", default_value_t = VoxPlateParams::default().hole)]
        hole: u32,
        /// Bar width B between and around the holes, in voxels.
        #[arg(long, value_name = "B", default_value_t = VoxPlateParams::default().bar)]
        bar: u32,
        /// Plate thickness T, in voxels.
        #[arg(long, value_name = "T", default_value_t = VoxPlateParams::default().thickness)]
        thickness: u32,
        #[command(flatten)]
        out: OutputArgs,
    },
}

#[derive(Args)]
struct GridArgs {
    /// Cells per axis: A,B for the plate (default 3,1); A,B,C for the
    /// lattice (default 2,2,2; C defaults to 0, a single layer).
    #[arg(long, value_name = "A,B[,C]", value_parser = parse_dims)]
    dims: Option<Dims>,
    /// Node spacing in voxels.
    #[arg(long, default_value_t = GridParams::DEFAULT_SPACING)]
    spacing: u32,
    /// Beam thickness in voxels (spacing - thickness >= 2).
    #[arg(long, default_value_t = GridParams::DEFAULT_THICKNESS)]
    thickness: u32,
}

#[derive(Args)]
struct OutputArgs {
    /// Apply a uniformly random rotation chosen by SEED (before any noise).
    #[arg(long, value_name = "SEED")]
    rotate: Option<u64>,
    /// Displace each vertex uniformly within ±A mean edge lengths per
    /// coordinate (0.05 if A is omitted; --jitter is the same option). Above
    /// about 0.3 the surface may self-intersect or cross a core curve.
    #[arg(
        long,
        visible_alias = "jitter",
        value_name = "A",
        num_args = 0..=1,
        default_missing_value = "0.05",
        allow_negative_numbers = true
    )]
    noise: Option<f64>,
    /// Seed of the noise (default 0; needs --noise).
    #[arg(long, value_name = "S", requires = "noise")]
    seed: Option<u64>,
    /// Write ASCII PLY instead of binary little endian.
    #[arg(long)]
    ascii: bool,
    /// Also write the core curves as JSON to this file ('-' for stdout).
    #[arg(long, value_name = "CORES.json")]
    cores: Option<PathBuf>,
    /// Output PLY file ('-' for stdout).
    #[arg(short = 'o', long = "output", value_name = "OUT.ply")]
    output: PathBuf,
}

/// Cell counts from `--dims` (a newtype, so clap takes one value, not a list).
#[derive(Clone, Debug)]
struct Dims(Vec<u32>);

fn parse_dims(s: &str) -> Result<Dims, String> {
    let dims = s
        .split(',')
        .map(|p| {
            p.trim()
                .parse::<u32>()
                .map_err(|e| format!("'{p}' is not a cell count: {e}"))
        })
        .collect::<Result<Vec<u32>, String>>()?;
    if !(2..=3).contains(&dims.len()) {
        return Err(format!("expected A,B or A,B,C, got {} values", dims.len()));
    }
    Ok(Dims(dims))
}

/// Failures, by exit status.
enum Failure {
    /// Bad options or parameters: exit 2.
    Usage(String),
    /// I/O failure: exit 1.
    Io(String),
}

impl From<ParamError> for Failure {
    fn from(e: ParamError) -> Self {
        Failure::Usage(e.0)
    }
}

fn grid_params(g: &GridArgs, default: [u32; 3], plate: bool) -> Result<GridParams, Failure> {
    let dims = g.dims.as_ref().map_or(default.to_vec(), |d| d.0.clone());
    let c = dims.get(2).copied().unwrap_or(0);
    if plate && c != 0 {
        return Err(Failure::Usage(format!(
            "plate: --dims takes A,B (the plate is one layer), got C = {c}"
        )));
    }
    let p = GridParams {
        a: dims[0],
        b: dims[1],
        c,
        spacing: g.spacing,
        thickness: g.thickness,
    };
    p.validate()?;
    Ok(p)
}

/// What to write: a shape built in memory, or a grid shape streamed to the
/// output (plate and lattice, which reach tens of millions of triangles).
enum Built {
    Held(Shape),
    Streamed(GridStream),
}

/// Validates the parameters and builds the shape (or prepares its stream);
/// returns it with the output options.
fn build(cmd: ShapeCmd) -> Result<(Built, OutputArgs), Failure> {
    use Built::{Held, Streamed};
    Ok(match cmd {
        ShapeCmd::Torus {
            major,
            minor,
            nu,
            nv,
            out,
        } => {
            let p = TorusParams {
                major,
                minor,
                nu,
                nv,
            };
            p.validate()?;
            (Held(hantun_gen::torus(&p)), out)
        }
        ShapeCmd::Knot {
            radius,
            segments,
            sides,
            out,
        } => {
            let p = KnotParams {
                radius,
                segments,
                sides,
            };
            p.validate()?;
            (Held(hantun_gen::knot(&p)), out)
        }
        ShapeCmd::Plate { grid, out } => {
            let p = grid_params(&grid, [3, 1, 0], true)?;
            (Streamed(GridStream::plate(&p)), out)
        }
        ShapeCmd::Lattice { grid, out } => {
            let p = grid_params(&grid, [2, 2, 2], false)?;
            (Streamed(GridStream::lattice(&p)), out)
        }
        ShapeCmd::Voxplate {
            k,
            hole,
            bar,
            thickness,
            out,
        } => {
            let p = VoxPlateParams {
                k,
                hole,
                bar,
                thickness,
            };
            p.validate()?;
            (Held(hantun_gen::voxplate(&p)), out)
        }
    })
}

/// Removes the temporary file on every path that does not rename it.
struct TempFile(Option<PathBuf>);

impl Drop for TempFile {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = fs::remove_file(p);
        }
    }
}

/// Writes `path` atomically through `body`, or to stdout if `path` is `-`.
fn write_output(
    path: &Path,
    body: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    if path == Path::new("-") {
        let mut out = io::stdout().lock();
        body(&mut out)?;
        return out.flush();
    }
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "not a file name"))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    // Same directory as the target, so the rename cannot cross file systems.
    let tmp_path = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let mut tmp = TempFile(Some(tmp_path.clone()));
    // The bodies buffer their own writes (write_ply) or write once.
    let mut file = File::create(&tmp_path)?;
    body(&mut file)?;
    file.sync_all()?;
    drop(file);
    fs::rename(&tmp_path, path)?;
    tmp.0 = None;
    Ok(())
}

fn run() -> Result<(), Failure> {
    let cli = Cli::parse();
    let start = Instant::now();
    let (built, out) = build(cli.shape)?;
    if let Some(a) = out.noise {
        if !(a.is_finite() && a >= 0.0) {
            return Err(Failure::Usage(format!(
                "--noise must be a non-negative number, got {a}"
            )));
        }
        if a > 0.3 {
            eprintln!(
                "hantun-gen: warning: noise {a} > 0.3 may break the embedding or the core curves"
            );
        }
    }
    let dash = Path::new("-");
    if out.output == dash && out.cores.as_deref() == Some(dash) {
        return Err(Failure::Usage(
            "--cores and -o cannot both write to stdout".into(),
        ));
    }

    let io_err = |what: &Path| {
        let what = what.display().to_string();
        move |e: io::Error| Failure::Io(format!("writing {what}: {e}"))
    };
    let write_cores = |json: String| match &out.cores {
        Some(path) => write_output(path, |w| writeln!(w, "{json}")).map_err(io_err(path)),
        None => Ok(()),
    };
    let (summary, timing) = match built {
        Built::Held(mut shape) => {
            if let Some(seed) = out.rotate {
                shape.rotate(seed);
            }
            if let Some(a) = out.noise {
                shape.add_noise(a, out.seed.unwrap_or(0));
            }
            let generated = start.elapsed();
            write_output(&out.output, |w| shape.write_ply(w, out.ascii))
                .map_err(io_err(&out.output))?;
            if out.cores.is_some() {
                write_cores(shape.cores_json())?;
            }
            let optimal = shape.optimal.map_or(String::new(), |o| {
                let jittered = out.noise.is_some_and(|a| a > 0.0);
                format!(
                    ", optimal handle {} (total {}), optimal tunnel {} (total {}){}",
                    o.handle,
                    o.handle_total,
                    o.tunnel,
                    o.tunnel_total,
                    if jittered { " before jitter" } else { "" }
                )
            });
            (
                format!(
                    "{}: {} vertices, {} faces, genus {}{}",
                    shape.name,
                    shape.positions.len(),
                    shape.faces.len(),
                    shape.genus,
                    optimal
                ),
                format!(
                    "generated in {:.2} s, total {:.2} s",
                    generated.as_secs_f64(),
                    start.elapsed().as_secs_f64()
                ),
            )
        }
        Built::Streamed(mut grid) => {
            // Same order as for a held shape: rotation, then noise.
            if let Some(seed) = out.rotate {
                grid = grid.rotate(seed);
            }
            if let Some(a) = out.noise {
                grid = grid.noise(a, out.seed.unwrap_or(0));
            }
            write_output(&out.output, |w| grid.write_ply(w, out.ascii))
                .map_err(io_err(&out.output))?;
            if out.cores.is_some() {
                write_cores(grid.cores_json())?;
            }
            (
                format!(
                    "{}: {} vertices, {} faces, genus {}",
                    grid.name(),
                    grid.vertex_count(),
                    grid.face_count(),
                    grid.genus()
                ),
                format!(
                    "generated and written in {:.2} s",
                    start.elapsed().as_secs_f64()
                ),
            )
        }
    };
    eprintln!("hantun-gen: {summary} ({timing})");
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(m)) => {
            eprintln!("hantun-gen: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Io(m)) => {
            eprintln!("hantun-gen: {m}");
            ExitCode::from(1)
        }
    }
}
