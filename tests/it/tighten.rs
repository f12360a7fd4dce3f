//! Step 6: tightening keeps the family's class and finds the short loops.

use hantun::schema::Family;
use hantun::tighten::{tighten, tighten_families, Classes, TightenMode, TightenOptions};
use hantun::topology::{components, surface::Surface};
use hantun::verify;
use hantun::Mesh;
use hantun_gen::{Shape, TorusParams};

fn mesh_of(s: &Shape) -> Mesh {
    Mesh {
        polygons: s.faces.len() as u64,
        positions: s.positions.clone().into(),
        triangles: s.faces.clone().into(),
    }
}

/// Start from the verifier's reference loops (sums of fundamental cycles: long), tighten.
fn tightened(s: &Shape) -> (Vec<f64>, Vec<f64>) {
    let mesh = mesh_of(s);
    let reference = verify::reference_loops(&mesh, "t".as_ref()).unwrap();
    let surface = Surface::extract(&mesh, &components(&mesh), 0, "t".as_ref()).unwrap();
    let ann = Classes::new(&surface);
    let mut out = (Vec::new(), Vec::new());
    for family in [Family::Handle, Family::Tunnel] {
        let loops: Vec<Vec<Vec<u32>>> = reference
            .loops
            .iter()
            .filter(|l| l.family == family)
            .map(|l| l.cycles.clone())
            .collect();
        let seeds: Vec<u32> = loops.iter().map(|l| l[0][0]).collect();
        let t = tighten(&surface, &ann, &loops, &seeds, &TightenOptions::default());
        eprintln!(
            "{family:?}: {} -> {} in {} rounds",
            t.before, t.after, t.rounds
        );
        let lengths = t
            .loops
            .iter()
            .map(|l| {
                l.iter()
                    .map(|w| hantun::loops::walk::length(&surface.positions, w))
                    .sum()
            })
            .collect();
        if family == Family::Handle {
            out.0 = lengths;
        } else {
            out.1 = lengths;
        }
    }
    out
}

#[test]
fn torus_loops_tighten_to_the_meridian_and_the_inner_longitude() {
    let p = TorusParams::default();
    let s = hantun_gen::torus(&p);
    let (h, t) = tightened(&s);
    let meridian = p.nv as f64 * 2.0 * p.minor * (std::f64::consts::PI / p.nv as f64).sin();
    let inner =
        p.nu as f64 * 2.0 * (p.major - p.minor) * (std::f64::consts::PI / p.nu as f64).sin();
    assert!(
        (h[0] - meridian).abs() <= 0.01 * meridian,
        "handle {} vs meridian {meridian}",
        h[0]
    );
    assert!(
        (t[0] - inner).abs() <= 0.01 * inner,
        "tunnel {} vs inner longitude {inner}",
        t[0]
    );
}

/// The default roots (a net, then the loops' vertices) against every vertex as a root, on a
/// genus-3 plate: the exhaustive mode is never longer (it holds every canonical loop), and
/// the default comes within 1 % of it, family by family.
#[test]
fn the_default_is_within_one_percent_of_exhaustive_tightening() {
    let shape = hantun_gen::plate(&hantun_gen::GridParams {
        spacing: 8,
        thickness: 4,
        ..hantun_gen::GridParams::plate(3, 1)
    });
    let mesh = mesh_of(&shape);
    let reference = verify::reference_loops(&mesh, "t".as_ref()).unwrap();
    let surface = Surface::extract(&mesh, &components(&mesh), 0, "t".as_ref()).unwrap();
    let ann = Classes::new(&surface);
    let families: Vec<Vec<Vec<Vec<u32>>>> = [Family::Handle, Family::Tunnel]
        .into_iter()
        .map(|f| {
            reference
                .loops
                .iter()
                .filter(|l| l.family == f)
                .map(|l| l.cycles.clone())
                .collect()
        })
        .collect();
    let seeds: Vec<u32> = families.iter().flatten().map(|l| l[0][0]).collect();
    let run = |mode| {
        let options = TightenOptions {
            mode,
            ..Default::default()
        };
        let silent = hantun::progress::Silent;
        tighten_families(&surface, &ann, &families, &seeds, &options, &silent)
    };
    let (fast, exhaustive) = (run(TightenMode::Fast), run(TightenMode::Exhaustive));
    for (f, e) in fast.iter().zip(&exhaustive) {
        assert_eq!(f.loops.len(), 3);
        assert!(
            e.after <= f.after * (1.0 + 1e-9),
            "{} vs {}",
            e.after,
            f.after
        );
        assert!(f.after <= e.after * 1.01, "{} vs {}", f.after, e.after);
        assert!(f.after < f.before);
    }
}
