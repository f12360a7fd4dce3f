//! Property: the loops do not depend on how a file happens to list the surface. A generated
//! closed surface with its vertices renumbered, its faces shuffled and its orientation
//! flipped (all faces, or a random half: then the reader's re-orientation must repair it)
//! gives loops that the independent checker certifies, of the same total lengths.

use hantun::pipeline::{find_loops, LoopOptions};
use hantun::schema::ParsedLoops;
use hantun::verify;
use hantun::Mesh;
use hantun_gen::{GridParams, Shape, TorusParams};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// splitmix64: a small generator for the shuffles, seeded by proptest.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            v.swap(i, self.below(i + 1));
        }
    }
}

fn mesh_of(positions: Vec<[f64; 3]>, faces: Vec<[u32; 3]>) -> Mesh {
    Mesh {
        polygons: faces.len() as u64,
        positions: positions.into(),
        triangles: faces.into(),
    }
}

/// Certified handle and tunnel totals of `mesh`.
fn certified_totals(mesh: &Mesh, name: &str) -> (f64, f64) {
    let r = find_loops(mesh, name.as_ref(), &LoopOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let file = ParsedLoops::parse(r.to_json().unwrap().as_bytes(), name.as_ref()).unwrap();
    let report = verify::verify(mesh, &file).unwrap();
    assert!(report.passed, "{name}: the checker refuses the loops");
    let sum = |l: &[hantun::schema::Loop]| l.iter().map(|x| x.length).sum::<f64>();
    (sum(&r.handles), sum(&r.tunnels))
}

fn shuffled(s: &Shape, rng: &mut Rng, flip_all: bool) -> Mesh {
    let n = s.positions.len();
    let mut perm: Vec<u32> = (0..n as u32).collect();
    rng.shuffle(&mut perm);
    let mut positions = vec![[0.0; 3]; n];
    for (old, &new) in perm.iter().enumerate() {
        positions[new as usize] = s.positions[old];
    }
    let mut faces: Vec<[u32; 3]> = s
        .faces
        .iter()
        .map(|t| {
            let t = t.map(|v| perm[v as usize]);
            let flip = flip_all || rng.below(2) == 1;
            let r = rng.below(3);
            let t = if flip { [t[0], t[2], t[1]] } else { t };
            [t[r], t[(r + 1) % 3], t[(r + 2) % 3]]
        })
        .collect();
    rng.shuffle(&mut faces);
    mesh_of(positions, faces)
}

#[test]
fn shuffled_renumbered_and_flipped_surfaces_give_certified_loops_of_equal_length() {
    let shapes = [
        hantun_gen::torus(&TorusParams {
            nu: 23,
            nv: 11,
            ..TorusParams::default()
        }),
        {
            let mut s = hantun_gen::plate(&GridParams::plate(2, 2));
            s.add_noise(0.01, 3);
            s
        },
    ];
    let reference: Vec<(f64, f64)> = shapes
        .iter()
        .map(|s| certified_totals(&mesh_of(s.positions.clone(), s.faces.clone()), &s.name))
        .collect();
    let mut runner = TestRunner::new(Config {
        cases: 16,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(
            &(0..shapes.len(), any::<bool>(), any::<u64>()),
            |(k, flip_all, seed)| {
                let mut rng = Rng(seed);
                let mesh = shuffled(&shapes[k], &mut rng, flip_all);
                let (h, t) = certified_totals(&mesh, &shapes[k].name);
                let (rh, rt) = reference[k];
                let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
                prop_assert!(
                    close(h, rh) && close(t, rt),
                    "{} (flip all: {flip_all}): handles {h} vs {rh}, tunnels {t} vs {rt}",
                    shapes[k].name
                );
                Ok(())
            },
        )
        .unwrap();
}
