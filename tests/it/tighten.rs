//! Step 6: tightening keeps the family's class and finds the short loops.

use hantun::schema::Family;
use hantun::tighten::{tighten, Classes, TightenOptions};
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
