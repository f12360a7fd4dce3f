//! `hantun-bench`: times hantun's stages on a mesh file and reports throughput and memory.
//!
//! A benchmark, not a test: it prints figures (triangles per second, bytes per triangle,
//! peak resident memory) for docs/benchmarks.md. Peak memory is the kernel's high-water mark
//! of this process (VmHWM); file pages of the memory-mapped input count in it while they are
//! resident, so the anonymous part (RssAnon) is printed too.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "hantun-bench", about = "Measure hantun's stages on a mesh")]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Read (decode) a mesh file as `hantun loops` does, `--repeat` times; report the best time.
    Read {
        /// The mesh file.
        file: PathBuf,
        /// How many times to read it (the first run also warms the page cache).
        #[arg(long, default_value_t = 3)]
        repeat: u32,
    },
    /// Read a mesh and analyze its topology (what `hantun info` does); report each stage.
    Info {
        /// The mesh file.
        file: PathBuf,
    },
    /// Time each step of the loop computation on the first component of a mesh.
    Loops {
        /// The mesh file.
        file: PathBuf,
        /// Stop after the Reeb graph and the lifted loops (skip Steps 4-5).
        #[arg(long)]
        reeb_only: bool,
    },
    /// Measure the machine itself: memory copy bandwidth, the latency of dependent random
    /// loads, and an integer loop that touches no memory. On a shared or virtual machine these
    /// drift; run it beside the other commands to tell the code's speed from the host's.
    Probe,
}

/// A field of /proc/self/status in bytes (Linux); 0 where unavailable.
fn status_bytes(field: &str) -> u64 {
    let text = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    text.lines()
        .find(|l| l.starts_with(field))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}

/// CPU time (user + system) of this process so far in seconds: the sum of its threads' run
/// times from /proc/self/task/*/schedstat (nanoseconds; Linux), or the clock ticks of
/// /proc/self/stat where schedstat is unavailable; 0 elsewhere. On a shared machine, CPU time
/// is what a stage costs; wall time also counts the waits for a core.
fn cpu_seconds() -> f64 {
    let from_tasks = std::fs::read_dir("/proc/self/task").ok().and_then(|dir| {
        let mut ns = 0u64;
        for task in dir.flatten() {
            let text = std::fs::read_to_string(task.path().join("schedstat")).ok()?;
            ns += text.split_whitespace().next()?.parse::<u64>().ok()?;
        }
        Some(ns as f64 * 1e-9)
    });
    from_tasks.unwrap_or_else(|| {
        let text = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
        // After the parenthesised command name come fields 3, 4, ...; utime and stime are
        // fields 14 and 15, in ticks of (nearly always) 1/100 s.
        let rest = text.rsplit_once(')').map_or("", |(_, r)| r);
        let f: Vec<&str> = rest.split_whitespace().collect();
        let tick = |i: usize| f.get(i).and_then(|x| x.parse::<u64>().ok()).unwrap_or(0);
        (tick(11) + tick(12)) as f64 / 100.0
    })
}

fn mib(b: u64) -> f64 {
    b as f64 / (1024.0 * 1024.0)
}

fn main() -> ExitCode {
    let args = Args::parse();
    let result = match args.command {
        Command::Read { file, repeat } => read(&file, repeat),
        Command::Info { file } => info(&file),
        Command::Loops { file, reeb_only } => loops(&file, reeb_only),
        Command::Probe => {
            probe();
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hantun-bench: {e}");
            ExitCode::from(if e.is_bad_input() { 2 } else { 1 })
        }
    }
}

fn read(file: &std::path::Path, repeat: u32) -> hantun::Result<()> {
    let size = std::fs::metadata(file).map(|m| m.len()).unwrap_or(0);
    let mut best = f64::INFINITY;
    let (mut counts, mut point_bytes) = ((0, 0), 24);
    for run in 0..repeat.max(1) {
        let t = Instant::now();
        // As `hantun loops` reads: float coordinates kept in single precision.
        let store = hantun::storage::Store::in_memory();
        let (mesh, _) = hantun::input::read_compact(file, None, &store)?;
        let s = t.elapsed().as_secs_f64();
        counts = (mesh.positions.len(), mesh.triangles.len());
        if let hantun::mesh::Positions::Single(_) = mesh.positions {
            point_bytes = 12;
        }
        println!(
            "run {run}: {:.3} s, {:.1} M triangles/s, RssAnon {:.0} MiB",
            s,
            counts.1 as f64 / s / 1e6,
            mib(status_bytes("RssAnon:"))
        );
        best = best.min(s);
    }
    let (v, f) = counts;
    println!("file: {} ({:.0} MiB)", file.display(), mib(size));
    println!("vertices: {v}, triangles: {f}");
    println!(
        "best read: {best:.3} s = {:.1} M triangles/s = {:.0} MiB/s",
        f as f64 / best / 1e6,
        mib(size) / best
    );
    let peak = status_bytes("VmHWM:");
    println!(
        "peak resident: {:.0} MiB ({:.1} bytes per triangle; the decoded arrays take {:.1})",
        mib(peak),
        peak as f64 / f.max(1) as f64,
        (v * point_bytes + f * 12) as f64 / f.max(1) as f64
    );
    Ok(())
}

fn info(file: &std::path::Path) -> hantun::Result<()> {
    let t = Instant::now();
    let mesh = hantun::input::read_mesh(file)?;
    let read = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let info = hantun::topology::analyze(&mesh);
    let analyze = t.elapsed().as_secs_f64();
    let f = mesh.triangles.len() as f64;
    println!(
        "vertices: {}, triangles: {}, genus: {:?}",
        info.vertices, info.faces, info.genus
    );
    println!("read: {read:.3} s ({:.1} M triangles/s)", f / read / 1e6);
    println!(
        "analyze: {analyze:.3} s ({:.1} M triangles/s)",
        f / analyze / 1e6
    );
    println!("peak resident: {:.0} MiB", mib(status_bytes("VmHWM:")));
    Ok(())
}

fn loops(file: &std::path::Path, reeb_only: bool) -> hantun::Result<()> {
    use hantun::{loops, reeb, topology};
    let (start, cpu_start) = (Instant::now(), cpu_seconds());
    let (mut t, mut cpu) = (Instant::now(), cpu_start);
    let mut lap = |what: &str, n: f64| {
        let s = t.elapsed().as_secs_f64();
        let c = cpu_seconds() - cpu;
        println!(
            "{what:<28} {s:>8.3} s  {:>7.2} M triangles/s  cpu {c:>8.3} s  {:>7.2} M triangles/s",
            n / s / 1e6,
            n / c / 1e6
        );
        (t, cpu) = (Instant::now(), cpu_seconds());
    };
    // As the CLI reads: float coordinates straight into single precision.
    let (mesh, _) = hantun::input::read_compact(file, None, &hantun::storage::Store::in_memory())?;
    let f = mesh.triangles.len() as f64;
    lap("read", f);
    // The CLI's path (pipeline::find_loops_owned, less its count of degenerate faces):
    // narrowed positions, the triangles mapped in place and spent, the components out of
    // the surface extraction (a separate union-find only when the mesh needs the general
    // path).
    let dir = reeb::DEFAULT_DIRECTION;
    let surface = match topology::surface::Surface::extract_all_closed_owned(mesh, dir) {
        Ok(s) => s,
        Err(mesh) => topology::surface::Surface::extract_all_general(&mesh, file, dir)?,
    }
    .swap_remove(0);
    lap("components + sort + surface", f);
    // Local ids are sweep positions: the sweep walks them in order.
    let (graph, stats) = reeb::sweep::run(&surface);
    lap("step 1: sweep (Reeb graph)", f);
    let reeb_stage = start.elapsed().as_secs_f64();
    let reeb_cpu = cpu_seconds() - cpu_start;
    println!(
        "{:<28} {reeb_stage:>8.3} s  {:>7.2} M triangles/s  cpu {reeb_cpu:>8.3} s  {:>7.2} M triangles/s  (read to Reeb graph, {} threads)",
        "reeb stage",
        f / reeb_stage / 1e6,
        f / reeb_cpu / 1e6,
        rayon::current_num_threads()
    );
    lap("(report)", 0.0);
    let cycles = loops::cycle_basis(&graph);
    lap("step 2: cycle basis", f);
    let initial = loops::lift(&surface, &graph, &cycles);
    let saddles = initial.saddles.clone();
    lap("step 3: lift (second sweep)", f);
    println!(
        "genus {}, Reeb graph {} nodes {} arcs, largest level set {} edges ({:.1} sqrt(V)), multiple saddles {}",
        surface.genus(),
        graph.nodes.len(),
        graph.arcs.len(),
        stats.max_level_set,
        stats.max_level_set as f64 / (surface.vertex_count() as f64).sqrt(),
        stats.multi_saddles
    );
    let total: usize = initial
        .lifted
        .iter()
        .chain(&initial.dual)
        .map(|w| w.len())
        .sum();
    println!(
        "initial loops: {} with {} edges in all",
        2 * cycles.len(),
        total
    );
    if !reeb_only {
        let basis: Vec<Vec<u32>> = initial.lifted.into_iter().chain(initial.dual).collect();
        let initial = loops::InitialLoops {
            saddles,
            lifted: Vec::new(),
            dual: Vec::new(),
            stats,
        };
        // The rings, as the pipeline hands them over (extract_all keeps no triangle list).
        let c = loops::classify::classify_bounded(
            surface.positions.points(),
            hantun::linking::Faces::Rings {
                starts: &surface.link_start,
                link: &surface.link,
            },
            &basis,
            cycles.len(),
            usize::MAX,
            surface.store(),
        )?;
        lap("steps 4-5: linking + classify", f);
        let ann = hantun::tighten::Classes::new(&surface);
        lap("annotations (tree-cotree)", f);
        let families: Vec<Vec<Vec<Vec<u32>>>> = [&c.handles, &c.tunnels]
            .iter()
            .map(|f| f.iter().map(|x| x.walks.clone()).collect())
            .collect();
        let mut seeds = initial.saddles.clone();
        seeds.extend(
            families
                .iter()
                .flatten()
                .filter_map(|l| l.iter().flatten().copied().min()),
        );
        let t = hantun::tighten::tighten_families(
            &surface,
            &ann,
            &families,
            &seeds,
            &Default::default(),
            &hantun::progress::Silent,
        );
        lap("step 6: tighten (both families)", f);
        let totals: Vec<(&str, f64, f64, u32)> = ["handles", "tunnels"]
            .into_iter()
            .zip(&t)
            .map(|(name, t)| (name, t.before, t.after, t.rounds))
            .collect();
        for (name, before, after, rounds) in totals {
            println!("{name}: {before:.4} -> {after:.4} in {rounds} rounds");
        }
        let len = |w: &[Vec<u32>]| -> f64 {
            w.iter()
                .map(|x| loops::walk::length(&surface.positions, x))
                .sum()
        };
        let h: f64 = c.handles.iter().map(|x| len(&x.walks)).sum();
        let tu: f64 = c.tunnels.iter().map(|x| len(&x.walks)).sum();
        println!("handles total length {h:.4}, tunnels total length {tu:.4}");
    }
    println!("peak resident: {:.0} MiB", mib(status_bytes("VmHWM:")));
    Ok(())
}

/// `hantun-bench probe`: three figures of the host, each a few hundred milliseconds.
fn probe() {
    const BYTES: usize = 256 << 20;
    // Copy: 4 copies of 256 MiB, counting the bytes read and written.
    let src = vec![1u8; BYTES];
    let mut dst = vec![2u8; BYTES];
    let t = Instant::now();
    for i in 0..4 {
        std::hint::black_box(&mut dst).copy_from_slice(std::hint::black_box(&src));
        dst[i] ^= 1;
    }
    let copy = 4.0 * 2.0 * BYTES as f64 / t.elapsed().as_secs_f64() / 1e9;
    std::hint::black_box(&dst);
    drop((src, dst));
    // Latency: a walk over one random cycle through 32M slots (256 MiB), each load
    // depending on the one before.
    let n = BYTES / 8;
    let mut next: Vec<u64> = (0..n as u64).collect();
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    let mut step = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    // Sattolo's shuffle: a single cycle through every slot.
    for i in (1..n).rev() {
        let j = (step() % i as u64) as usize;
        next.swap(i, j);
    }
    let hops = 2_000_000;
    let t = Instant::now();
    let mut at = 0u64;
    for _ in 0..hops {
        at = next[at as usize];
    }
    let chase = t.elapsed().as_secs_f64() / hops as f64 * 1e9;
    std::hint::black_box(at);
    drop(next);
    // Integer loop: 300M steps of a recurrence in registers (a shift, an exclusive or and a
    // multiplication, each step waiting on the one before; the shift keeps the compiler from
    // folding steps together as it would those of an affine map).
    let t = Instant::now();
    let mut h = 1u64;
    for _ in 0..300_000_000u64 {
        h ^= h >> 29;
        h = h.wrapping_mul(6_364_136_223_846_793_005);
    }
    std::hint::black_box(h);
    let int = t.elapsed().as_secs_f64();
    println!("copy {copy:.1} GB/s  chase {chase:.0} ns  integer loop {int:.3} s");
}
