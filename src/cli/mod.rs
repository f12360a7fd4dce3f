//! The subcommands: each turns parsed options into library calls and prints the result.

pub mod alloc;
pub mod monitor;
pub mod render;
pub mod verify;

use std::io::{self, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use hantun::input::Format;
use hantun::progress::{Observer, Phase};
use hantun::schema::LoopsFile;
use hantun::storage::Store;
use hantun::topology::{self, MeshInfo};
use hantun::{input, run, Error, Mesh};

/// Why a subcommand stopped.
pub enum Failure {
    /// A library error, with its own exit code.
    Lib(Error),
    /// Stdout was closed by the reader (`| head`): not a failure.
    BrokenPipe,
    /// `hantun verify` read and checked the loops, and they did not pass (exit 3).
    VerificationFailed,
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::Lib(e)
    }
}

pub(crate) fn stdout_failure(e: io::Error) -> Failure {
    if e.kind() == io::ErrorKind::BrokenPipe {
        Failure::BrokenPipe
    } else {
        Failure::Lib(Error::Write {
            path: "<stdout>".into(),
            source: e,
        })
    }
}

/// `hantun info FILE [--json] [--format F] [--no-intersections]`.
pub fn info(
    file: &Path,
    json: bool,
    format: Option<InputFormat>,
    intersections: bool,
) -> Result<(), Failure> {
    // The default budget of `hantun loops` (half the available memory, at most three
    // quarters of the data limit): the mesh and the analysis's tables (`analyze` takes the
    // mesh's store) spill to the system's temporary directory beyond it, so that `info`
    // runs wherever `loops` does. Where no file can be made there, everything stays on the
    // heap, as before there was a budget.
    let store = run::Options::default()
        .store()
        .unwrap_or_else(|_| Store::in_memory());
    let (mesh, _) = input::read(file, format.map(Format::from), &store)?;
    let mut info = topology::analyze(&mesh);
    if intersections {
        info.self_intersections = Some(topology::intersect::self_intersections(&mesh));
    }
    let mut out = io::stdout().lock();
    let text = if json {
        let mut s = serde_json::to_string_pretty(&info)
            .map_err(|e| Failure::Lib(Error::Internal(format!("JSON encoding: {e}"))))?;
        s.push('\n');
        s
    } else {
        human(file, &info)
    };
    out.write_all(text.as_bytes()).map_err(stdout_failure)?;
    out.flush().map_err(stdout_failure)
}

fn yes_no(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

fn human(file: &Path, i: &MeshInfo) -> String {
    let mut s = String::new();
    let mut line = |k: &str, v: String| s.push_str(&format!("{k:<24}{v}\n"));
    line("file", file.display().to_string());
    line("vertices", i.vertices.to_string());
    line("edges", i.edges.to_string());
    line("faces", i.faces.to_string());
    if i.polygons != i.faces {
        line("polygons in file", i.polygons.to_string());
    }
    line("components", i.components.to_string());
    line("closed", yes_no(i.closed).into());
    line("boundary loops", i.boundary_loops.to_string());
    line(
        "manifold",
        format!(
            "{} ({} non-manifold edges, {} non-manifold vertices)",
            yes_no(i.manifold),
            i.non_manifold_edges,
            i.non_manifold_vertices
        ),
    );
    line(
        "orientable",
        i.orientable
            .map_or("undefined (non-manifold edges)".into(), |o| {
                yes_no(o).into()
            }),
    );
    line(
        "consistently oriented",
        format!(
            "{} ({} inconsistent edges)",
            yes_no(i.consistently_oriented),
            i.inconsistent_edges
        ),
    );
    line("degenerate faces", i.degenerate_faces.to_string());
    line("duplicate faces", i.duplicate_faces.to_string());
    if i.isolated_vertices > 0 {
        line("isolated vertices", i.isolated_vertices.to_string());
    }
    self_intersection_lines(&mut line, i);
    line("euler characteristic", i.euler_characteristic.to_string());
    line(
        "genus",
        i.genus.map_or("undefined".into(), |g| g.to_string()),
    );
    if i.per_component.len() > 1 {
        for c in i.per_component.iter().take(20) {
            line(
                &format!("  component {}", c.component),
                format!(
                    "{} vertices, {} faces, {} boundary loops, genus {}",
                    c.vertices,
                    c.faces,
                    c.boundary_loops,
                    c.genus.map_or("undefined".into(), |g| g.to_string())
                ),
            );
        }
        if i.per_component.len() > 20 {
            line(
                "  ...",
                format!(
                    "{} more components (see --json)",
                    i.per_component.len() - 20
                ),
            );
        }
    }
    s
}

/// The `self-intersecting` line of `hantun info` (and `zero-area faces` when there are any).
fn self_intersection_lines(line: &mut impl FnMut(&str, String), i: &MeshInfo) {
    let Some(x) = &i.self_intersections else {
        line(
            "self-intersecting",
            "not checked (--no-intersections)".into(),
        );
        return;
    };
    let what = if i.polygons != i.faces {
        "triangles"
    } else {
        "faces"
    };
    match (x.first_pair, x.first_pair_shared_vertices) {
        (Some([a, b]), Some(shared)) => line(
            "self-intersecting",
            format!(
                "yes ({} pairs: {} sharing no vertex, {} sharing a vertex, {} folded at an edge; first: {what} {a} and {b}, {})",
                x.pairs,
                x.pairs_sharing_no_vertex,
                x.pairs_sharing_a_vertex,
                x.pairs_sharing_an_edge,
                topology::intersect::describe_shared(shared)
            ),
        ),
        _ => line("self-intersecting", "no".into()),
    }
    if let Some(f) = x.first_zero_area_face {
        line(
            "zero-area faces",
            format!("{} (first: {what} {f})", x.zero_area_faces),
        );
    }
}

/// Parses `x,y,z` into a direction.
pub fn parse_direction(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected three numbers `x,y,z`, got `{s}`"));
    }
    let mut d = [0.0; 3];
    for (c, p) in d.iter_mut().zip(&parts) {
        *c = p
            .parse::<f64>()
            .map_err(|_| format!("`{p}` is not a number"))?;
        if !c.is_finite() {
            return Err(format!("`{p}` is not a finite number"));
        }
    }
    if d == [0.0; 3] {
        return Err("the direction must not be zero".into());
    }
    Ok(d)
}

/// Options of `hantun loops`.
#[derive(clap::Args)]
pub struct LoopsArgs {
    /// The mesh (PLY, OFF, OBJ or STL, optionally gzip-compressed); `-` reads standard
    /// input.
    pub mesh: PathBuf,
    /// The mesh's format, when neither its first bytes nor its name tell (standard input).
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub format: Option<InputFormat>,
    /// The loops file to write (JSON); `-` writes to standard output.
    #[arg(short = 'o', long = "output", value_name = "LOOPS.json")]
    pub output: PathBuf,
    /// Also write the loops as OBJ line elements (`l a b`, one per edge) over the input
    /// vertices.
    #[arg(long, value_name = "LOOPS.obj")]
    pub obj: Option<PathBuf>,
    /// Also write the mesh with the loops as PLY edge elements (binary little-endian), each
    /// edge's family, loop and color (handles orange, tunnels blue) in a `loop_edge`
    /// element beside them; for MeshLab, Blender and trimesh.
    #[arg(long, value_name = "LOOPS.ply")]
    pub ply: Option<PathBuf>,
    /// Also write the loops as legacy VTK (4.2, binary): one line cell per loop edge over
    /// the input vertices, cell data `family` (0 handle, 1 tunnel) and `loop`; for
    /// ParaView, pyvista and meshio.
    #[arg(long, value_name = "LOOPS.vtk")]
    pub vtk: Option<PathBuf>,
    /// Height direction of the Reeb graph, `x,y,z` (default: a fixed generic direction).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_direction, allow_hyphen_values = true)]
    pub direction: Option<[f64; 3]>,
    /// Worker threads (default: all cores). The result is the same for any count.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Print no summary on stderr.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Write Step 5's loops as they are, without tightening them (Step 6).
    #[arg(long)]
    pub no_tighten: bool,
    /// The most rounds of tightening after the first.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub max_rounds: u32,
    /// How tightening chooses the roots of its shortest-path trees: `fast` (the vertices of
    /// the current loops, round after round) or `exhaustive` (every vertex: the best family
    /// that Algorithm 2's candidates hold; a tree per vertex, for meshes up to about 50K
    /// vertices, as a reference).
    #[arg(long, value_enum, value_name = "MODE", default_value_t = Tighten::Fast)]
    pub tighten: Tighten,
    /// Bound on the process's anonymous memory, e.g. `768M`, `4G`: arrays of the mesh's
    /// size beyond 1/4 of it go to memory-mapped spill files in the work directory, and the
    /// linking step works in blocks within half of it (default:
    /// half the available memory, at most 3/4 of the data limit `prlimit --data` sets).
    #[arg(long, value_name = "SIZE", value_parser = hantun::storage::budget::parse_size)]
    pub memory_budget: Option<u64>,
    /// Directory for spill files (default: the system's temporary directory, `TMPDIR` or
    /// `/tmp`). Spill files have no name: nothing is left in it, even after `kill -9`.
    #[arg(long, value_name = "DIR")]
    pub work_dir: Option<PathBuf>,
    /// What to do with holes (boundary loops): `seal` closes each with a cone over its
    /// centroid, as the paper does (loops then avoid the seals, and each hole is reported
    /// in the JSON); `error` refuses a mesh with boundary.
    #[arg(long, value_enum, value_name = "MODE", default_value_t = Holes::Seal)]
    pub holes: Holes,
    /// Merge vertices at identical positions before anything else (reported as a warning);
    /// the vertex list keeps its ids.
    #[arg(long)]
    pub weld: bool,
    /// Print time and memory per phase on stderr and add them to the JSON (`"stats"`;
    /// the file is then no longer byte-identical from run to run).
    #[arg(long)]
    pub stats: bool,
    /// What to do when triangles of the mesh intersect each other, so that it is not an
    /// embedded surface and its handles and tunnels are not defined: `warn` (go on, with a
    /// warning on stderr and in the loops file), `error` (stop with exit code 2 and write
    /// nothing) or `ignore` (skip the check).
    #[arg(long, value_enum, value_name = "WHAT", default_value_t = SelfIntersectionPolicy::Warn)]
    pub self_intersections: SelfIntersectionPolicy,
}

/// `hantun loops --self-intersections`: the names of [`run::SelfIntersections`], whose policy
/// the library applies.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SelfIntersectionPolicy {
    /// Go on with a warning.
    Warn,
    /// Stop with exit code 2.
    Error,
    /// Do not check.
    Ignore,
}

impl From<SelfIntersectionPolicy> for run::SelfIntersections {
    fn from(p: SelfIntersectionPolicy) -> Self {
        match p {
            SelfIntersectionPolicy::Warn => run::SelfIntersections::Warn,
            SelfIntersectionPolicy::Error => run::SelfIntersections::Error,
            SelfIntersectionPolicy::Ignore => run::SelfIntersections::Ignore,
        }
    }
}

/// `--format`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum InputFormat {
    /// Stanford PLY (ASCII or binary).
    Ply,
    /// OFF.
    Off,
    /// Wavefront OBJ.
    Obj,
    /// STL (binary or ASCII).
    Stl,
}

impl From<InputFormat> for Format {
    fn from(f: InputFormat) -> Format {
        match f {
            InputFormat::Ply => Format::Ply,
            InputFormat::Off => Format::Off,
            InputFormat::Obj => Format::Obj,
            InputFormat::Stl => Format::Stl,
        }
    }
}

/// `--tighten`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Tighten {
    /// Roots on the current loops.
    Fast,
    /// Every vertex a root.
    Exhaustive,
}

impl From<Tighten> for hantun::tighten::TightenMode {
    fn from(t: Tighten) -> Self {
        match t {
            Tighten::Fast => hantun::tighten::TightenMode::Fast,
            Tighten::Exhaustive => hantun::tighten::TightenMode::Exhaustive,
        }
    }
}

/// `--holes`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Holes {
    /// Seal each hole with a cone over its centroid.
    Seal,
    /// Refuse a mesh with boundary.
    Error,
}

impl From<Holes> for hantun::topology::holes::HolePolicy {
    fn from(h: Holes) -> Self {
        match h {
            Holes::Seal => hantun::topology::holes::HolePolicy::Seal,
            Holes::Error => hantun::topology::holes::HolePolicy::Error,
        }
    }
}

/// On Ctrl-C, SIGTERM (what supervisors send) or SIGHUP: a message and exit 130 at once.
/// Nothing needs removing: spill files and unfinished outputs have no name and vanish with
/// the process, as they do on SIGKILL.
pub(crate) fn exit_on_interrupt() {
    let _ = ctrlc::set_handler(move || {
        let _ = writeln!(io::stderr(), "hantun: interrupted");
        std::process::exit(130);
    });
}

fn print_stats(s: &hantun::schema::RunStats) {
    let mib = |b: u64| b as f64 / (1 << 20) as f64;
    let mut err = io::stderr().lock();
    let _ = writeln!(
        err,
        "hantun: stats: {:.3} s, {} threads, peak resident {:.0} MiB, peak anonymous {:.0} MiB, budget {}, spilled {:.0} MiB (at most {:.0} MiB at once)",
        s.seconds,
        s.threads,
        mib(s.peak_resident),
        mib(s.peak_anonymous),
        s.memory_budget.map_or("none".into(), |b| format!("{:.0} MiB", mib(b))),
        mib(s.spilled),
        mib(s.spilled_peak)
    );
}

pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    if a.as_os_str() == "-" || b.as_os_str() == "-" {
        return false;
    }
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

/// `hantun loops MESH -o LOOPS.json [--obj LOOPS.obj] [--ply LOOPS.ply] [--vtk LOOPS.vtk] ...`.
pub fn loops(args: LoopsArgs) -> Result<(), Failure> {
    refuse_to_overwrite_input(&args)?;
    if args.threads == Some(0) {
        return Err(Failure::Lib(Error::Options(
            "--threads must be at least 1".into(),
        )));
    }
    let start = Instant::now();
    let options = run_options(&args);
    let store = options.store()?;
    exit_on_interrupt();
    options.in_pool(|| Ok(loops_in_pool(&args, &options, &store, start)))?
}

/// The options of the library's run (`hantun::run`) that `args` choose.
fn run_options(args: &LoopsArgs) -> run::Options {
    run::Options {
        format: args.format.map(Format::from),
        loops: hantun::pipeline::LoopOptions {
            holes: args.holes.into(),
            direction: args.direction,
            tighten: (!args.no_tighten).then(|| hantun::tighten::TightenOptions {
                max_rounds: args.max_rounds,
                mode: args.tighten.into(),
                ..Default::default()
            }),
        },
        weld: args.weld,
        self_intersections: args.self_intersections.into(),
        memory_budget: args.memory_budget,
        work_dir: args.work_dir.clone(),
        threads: args.threads,
    }
}

/// No output may be the input mesh.
fn refuse_to_overwrite_input(args: &LoopsArgs) -> Result<(), Failure> {
    for out in std::iter::once(&args.output)
        .chain(args.obj.as_ref())
        .chain(args.ply.as_ref())
        .chain(args.vtk.as_ref())
    {
        if same_file(out, &args.mesh) {
            return Err(Failure::Lib(Error::Options(format!(
                "the output {} is the input mesh; refusing to overwrite it",
                out.display()
            ))));
        }
    }
    Ok(())
}

/// `hantun loops` on the run's worker threads: the library's run, then the files and the
/// messages.
fn loops_in_pool(
    args: &LoopsArgs,
    options: &run::Options,
    store: &Store,
    start: Instant,
) -> Result<(), Failure> {
    let bars = !args.quiet && io::stderr().is_terminal();
    let monitor = monitor::Monitor::new(bars, args.stats);
    let prepared = run::read(&args.mesh, options, store, &monitor)?;
    // Shown before the long part of the run; recorded first in the loops file.
    let printed_early = match (prepared.self_intersections(), args.quiet) {
        (Some(x), false) => {
            let _ = writeln!(io::stderr(), "hantun: warning: {}", x.warning);
            1
        }
        (Some(_), true) => 1,
        (None, _) => 0,
    };
    // The views are drawn over the input mesh: only then is it kept to the end.
    let views = args.obj.is_some() || args.ply.is_some() || args.vtk.is_some();
    let found = prepared.find_loops(options, &monitor, views)?;
    let mut result = found.loops;
    // A spill file that the work directory could not hold (a full disk) ends the run here at
    // the latest, before anything is written.
    store.check()?;
    monitor.begin(Phase::Write, 0);
    if let Some(mesh) = &found.mesh {
        write_views(args, &result, mesh)?;
    }
    if args.stats {
        // Figures up to here; the JSON itself is written after.
        let stats = run_stats(monitor, store, start);
        print_stats(&stats);
        result.stats = Some(stats);
    } else {
        monitor.finish();
    }
    hantun::output::write_atomic(&args.output, result.to_json()?.as_bytes()).map_err(
        |e| match e {
            Error::Write { source, .. } if source.kind() == io::ErrorKind::BrokenPipe => {
                Failure::BrokenPipe
            }
            e => Failure::Lib(e),
        },
    )?;
    if !args.quiet {
        print_summary(&result, printed_early, start);
    }
    Ok(())
}

/// The OBJ, PLY and VTK views of the loops over `mesh`, those that `args` ask for.
fn write_views(args: &LoopsArgs, result: &LoopsFile, mesh: &Mesh) -> Result<(), Failure> {
    // The VTK view is the one that can refuse a mesh (too many vertices): before anything
    // is written, so that an error leaves every output as it was.
    let vtk_bytes = match &args.vtk {
        Some(_) => Some(result.to_vtk(&mesh.positions)?),
        None => None,
    };
    // Views first, the loops file last: a pipeline that waits for the JSON finds the rest.
    if let Some(obj) = &args.obj {
        hantun::output::write_atomic(obj, result.to_obj(&mesh.positions).as_bytes())?;
    }
    if let Some(ply) = &args.ply {
        hantun::output::write_atomic(ply, &result.to_ply(&mesh.positions, &mesh.triangles))?;
    }
    if let (Some(vtk), Some(bytes)) = (&args.vtk, vtk_bytes) {
        hantun::output::write_atomic(vtk, &bytes)?;
    }
    Ok(())
}

/// The `--stats` figures of the run so far.
fn run_stats(monitor: monitor::Monitor, store: &Store, start: Instant) -> hantun::schema::RunStats {
    let (phases, peak_anon) = monitor.finish();
    let st = store.stats();
    hantun::schema::RunStats {
        threads: rayon::current_num_threads(),
        memory_budget: store.budget(),
        seconds: start.elapsed().as_secs_f64(),
        peak_resident: monitor::status_bytes("VmHWM:"),
        peak_anonymous: peak_anon,
        heap_arrays_peak: st.heap_peak,
        spilled: st.spilled,
        spilled_peak: st.spilled_peak,
        phases,
    }
}

/// The warnings not printed yet and a line per component, on stderr.
fn print_summary(result: &LoopsFile, printed_early: usize, start: Instant) {
    let mut err = io::stderr().lock();
    for w in &result.warnings[printed_early..] {
        let _ = writeln!(err, "hantun: warning: {w}");
    }
    for c in &result.components {
        let total = |loops: &[hantun::schema::Loop]| -> (usize, f64) {
            let mine: Vec<_> = loops
                .iter()
                .filter(|l| l.component == c.component)
                .collect();
            (mine.len(), mine.iter().map(|l| l.length).sum::<f64>() + 0.0)
        };
        let (nh, lh) = total(&result.handles);
        let (nt, lt) = total(&result.tunnels);
        let _ = writeln!(
            err,
            "hantun: component {}: genus {}, {} vertices; {nh} handles (total length {lh:.6}), {nt} tunnels (total length {lt:.6})",
            c.component, c.genus, c.vertices
        );
    }
    let _ = writeln!(
        err,
        "hantun: done in {:.3} s",
        start.elapsed().as_secs_f64()
    );
}
