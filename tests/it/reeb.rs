//! The Reeb graph sweep: on every closed surface it has exactly g independent cycles, for
//! every direction, and its nodes are the critical vertices.

use hantun::reeb::{self, sweep};
use hantun::topology::{components, surface::Surface};
use hantun::Mesh;
use hantun_gen::{GridParams, KnotParams, TorusParams};

use super::util::shared_meshes;

fn mesh_of(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Mesh {
    Mesh {
        polygons: triangles.len() as u64,
        positions: positions.into(),
        triangles: triangles.into(),
    }
}

fn directions() -> Vec<[f64; 3]> {
    vec![
        reeb::DEFAULT_DIRECTION,
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0],
        [0.6, -0.48, 0.64],
    ]
}

/// Sweeps the first component of `mesh` along each direction, as the pipeline does: the
/// surface extracted in that direction's sweep order.
fn check(name: &str, mesh: &Mesh) {
    let labels = components(mesh);
    for dir in directions() {
        let s = &Surface::extract_ordered(mesh, &labels, 0, name.as_ref(), dir).unwrap();
        assert!(reeb::in_sweep_order(s, dir), "{name} along {dir:?}");
        let (graph, stats) = sweep::run(s);
        assert_eq!(
            graph.cycle_rank(),
            s.genus() as i64,
            "{name} along {dir:?}: {stats:?}"
        );
        assert!(
            graph.arcs.iter().all(|a| a.hi != u32::MAX),
            "{name}: every arc closes"
        );
        for a in &graph.arcs {
            let (lo, hi) = (
                graph.nodes[a.lo as usize].vertex,
                graph.nodes[a.hi as usize].vertex,
            );
            assert!(lo < hi, "{name}: arcs go up");
        }
    }
}

#[test]
fn reeb_graph_of_generated_shapes_has_g_cycles() {
    let mut shapes = vec![
        hantun_gen::torus(&TorusParams::default()),
        hantun_gen::knot(&KnotParams::default()),
        hantun_gen::plate(&GridParams::plate(3, 2)),
        hantun_gen::lattice(&GridParams::lattice(2, 2, 2)),
    ];
    let mut noisy = shapes.clone();
    for (i, s) in noisy.iter_mut().enumerate() {
        s.rotate(i as u64 + 1);
        s.add_noise(0.2, 5);
    }
    shapes.extend(noisy);
    for s in shapes {
        let name = format!("{} g{}", s.name, s.genus);
        check(&name, &mesh_of(s.positions, s.faces));
    }
}

#[test]
fn reeb_graph_of_shared_meshes_has_g_cycles() {
    let dir = shared_meshes();
    for name in [
        "eight",
        "3holes",
        "kitten",
        "casting",
        "heptoroid",
        "tray_bottom_cad",
        "boot",
    ] {
        let mesh = hantun::input::read_mesh(&dir.join(format!("{name}.ply"))).unwrap();
        check(name, &mesh);
    }
}
