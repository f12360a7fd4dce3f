//! Steps 1 to 5 end to end, checked independently of the pipeline's linking code: every
//! handle has even linking number with every exterior core curve of the generated shape and
//! the handles' linking matrix with the interior cores has rank g; symmetrically for tunnels.
//! Linking numbers here come from `hantun_gen::check` (an exact crossing count).

use hantun::pipeline::{find_loops, LoopOptions};
use hantun::schema::{Loop, LoopsFile};
use hantun::Mesh;
use hantun_gen::{check, GridParams, KnotParams, Shape, TorusParams};

use super::lift::z2_rank;
use super::util::{hantun, shared_meshes};

fn mesh_of(s: &Shape) -> Mesh {
    Mesh {
        polygons: s.faces.len() as u64,
        positions: s.positions.clone().into(),
        triangles: s.faces.clone().into(),
    }
}

/// Z2 linking numbers of a loop (all its pieces) with a family of core curves, as bits.
fn link_bits(mesh: &Mesh, l: &Loop, cores: &[Vec<[f64; 3]>]) -> u128 {
    let mut bits = 0u128;
    for (j, core) in cores.iter().enumerate() {
        let mut lk = 0i64;
        for c in &l.cycles {
            let poly: Vec<[f64; 3]> = c.iter().map(|&v| mesh.positions[v as usize]).collect();
            lk += check::linking_number(&poly, core);
        }
        bits |= (lk.rem_euclid(2) as u128) << j;
    }
    bits
}

fn assert_walks_on_edges(name: &str, mesh: &Mesh, l: &Loop) {
    let mut edges = std::collections::HashSet::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    assert!(!l.cycles.is_empty(), "{name}: an empty loop");
    for c in &l.cycles {
        assert!(c.len() >= 3, "{name}: a piece of {} vertices", c.len());
        for i in 0..c.len() {
            let (a, b) = (c[i], c[(i + 1) % c.len()]);
            assert!(
                edges.contains(&(a.min(b), a.max(b))),
                "{name}: ({a}, {b}) is not an edge"
            );
        }
    }
    assert!(l.length > 0.0);
}

pub fn check_against_cores(name: &str, s: &Shape, result: &LoopsFile) {
    let mesh = mesh_of(s);
    let g = s.genus as usize;
    assert_eq!(result.handles.len(), g, "{name}: handles");
    assert_eq!(result.tunnels.len(), g, "{name}: tunnels");
    let mut handle_rows = Vec::new();
    for (i, h) in result.handles.iter().enumerate() {
        assert_walks_on_edges(name, &mesh, h);
        assert_eq!(
            link_bits(&mesh, h, &s.exterior),
            0,
            "{name}: handle {i} links an exterior core"
        );
        handle_rows.push(link_bits(&mesh, h, &s.interior));
    }
    assert_eq!(
        z2_rank(handle_rows),
        g,
        "{name}: handles against interior cores"
    );
    let mut tunnel_rows = Vec::new();
    for (i, t) in result.tunnels.iter().enumerate() {
        assert_walks_on_edges(name, &mesh, t);
        assert_eq!(
            link_bits(&mesh, t, &s.interior),
            0,
            "{name}: tunnel {i} links an interior core"
        );
        tunnel_rows.push(link_bits(&mesh, t, &s.exterior));
    }
    assert_eq!(
        z2_rank(tunnel_rows),
        g,
        "{name}: tunnels against exterior cores"
    );
}

fn variants(name: &str, s: Shape) -> Vec<(String, Shape)> {
    let mut rotated = s.clone();
    rotated.rotate(17);
    let mut noisy = rotated.clone();
    noisy.add_noise(0.1, 23);
    vec![
        (name.to_string(), s),
        (format!("{name} rotated"), rotated),
        (format!("{name} rotated+noise"), noisy),
    ]
}

fn run_all(shapes: Vec<(String, Shape)>) {
    let sum = |l: &[Loop]| l.iter().map(|x| x.length).sum::<f64>();
    for (name, s) in shapes {
        let mesh = mesh_of(&s);
        // Tightened and Step 5's loops along the default direction, Step 5's along another.
        let step5 = |direction| LoopOptions {
            direction,
            tighten: None,
            ..LoopOptions::default()
        };
        let mut results = Vec::new();
        for options in [
            LoopOptions::default(),
            step5(None),
            step5(Some([0.0, 0.0, 1.0])),
        ] {
            let r = find_loops(&mesh, name.as_ref(), &options)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            check_against_cores(&format!("{name} {options:?}"), &s, &r);
            results.push(r);
        }
        // Tightening never lengthens a family.
        assert!(
            sum(&results[0].handles) <= sum(&results[1].handles) + 1e-9,
            "{name}: handles got longer"
        );
        assert!(
            sum(&results[0].tunnels) <= sum(&results[1].tunnels) + 1e-9,
            "{name}: tunnels got longer"
        );
    }
}

#[test]
fn torus_loops_are_within_one_percent_of_the_meridian_and_the_inner_longitude() {
    let p = TorusParams::default();
    let s = hantun_gen::torus(&p);
    let r = find_loops(&mesh_of(&s), "torus".as_ref(), &LoopOptions::default()).unwrap();
    let meridian = p.nv as f64 * 2.0 * p.minor * (std::f64::consts::PI / p.nv as f64).sin();
    let inner =
        p.nu as f64 * 2.0 * (p.major - p.minor) * (std::f64::consts::PI / p.nu as f64).sin();
    let (h, t) = (r.handles[0].length, r.tunnels[0].length);
    assert!(
        (h - meridian).abs() <= 0.01 * meridian,
        "handle {h} vs meridian {meridian}"
    );
    assert!(
        (t - inner).abs() <= 0.01 * inner,
        "tunnel {t} vs inner longitude {inner}"
    );
    assert!(r.handles[0].simple && r.tunnels[0].simple);
}

#[test]
fn torus_handles_and_tunnels() {
    run_all(variants(
        "torus",
        hantun_gen::torus(&TorusParams::default()),
    ));
}

#[test]
fn knotted_tube_tunnel_does_not_link_the_core() {
    // A naive method returns a longitude that links the knotted core; the tunnel must not.
    run_all(variants(
        "trefoil",
        hantun_gen::knot(&KnotParams::default()),
    ));
}

#[test]
fn plates_of_genus_2_to_9() {
    let mut shapes = Vec::new();
    for (a, b) in [
        (2, 1),
        (3, 1),
        (2, 2),
        (5, 1),
        (3, 2),
        (7, 1),
        (4, 2),
        (3, 3),
    ] {
        shapes.extend(variants(
            &format!("plate {a}x{b}"),
            hantun_gen::plate(&GridParams::plate(a, b)),
        ));
    }
    run_all(shapes);
}

#[test]
fn lattice_of_genus_28() {
    run_all(variants(
        "lattice 2x2x2",
        hantun_gen::lattice(&GridParams::lattice(2, 2, 2)),
    ));
}

#[test]
fn shared_closed_meshes_give_g_handles_and_g_tunnels() {
    let dir = shared_meshes();
    for (name, g) in [
        ("kitten", 1),
        ("rocker_arm", 1),
        ("eight", 2),
        ("cup", 2),
        ("3holes", 3),
        ("fertility", 4),
        ("botijo", 5),
        ("rolling_stage", 7),
        ("casting", 9),
        ("boot", 12),
        ("heptoroid", 22),
        ("tray_bottom_cad", 23),
    ] {
        let path = dir.join(format!("{name}.ply"));
        let mesh = hantun::input::read_mesh(&path).unwrap();
        let r = find_loops(&mesh, &path, &LoopOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        // The original program's shortest valid run seen in 13 runs on the project machine
        // (handle total, tunnel total; issue 18); ours must not be longer (the figures are
        // rounded to 4-5 digits).
        let original = match name {
            "eight" => Some((2.2505, 3.5853)),
            "3holes" => Some((2.4099, 1.4805)),
            "casting" => Some((2.1729, 2.0116)),
            "kitten" => Some((0.5004, 1.5171)),
            "rocker_arm" => Some((0.7246, 0.8005)),
            "fertility" => Some((186.79, 706.40)),
            "heptoroid" => Some((33.362, 119.79)),
            "boot" => Some((0.1797, 0.3069)),
            "botijo" => Some((84.155, 303.66)),
            "rolling_stage" => Some((9.3819, 7.5105)),
            _ => None,
        };
        if let Some((h, t)) = original {
            let sum = |l: &[Loop]| l.iter().map(|x| x.length).sum::<f64>();
            let (ours_h, ours_t) = (sum(&r.handles), sum(&r.tunnels));
            assert!(
                ours_h <= h * 1.0002,
                "{name}: handles {ours_h} vs the original's {h}"
            );
            assert!(
                ours_t <= t * 1.0002,
                "{name}: tunnels {ours_t} vs the original's {t}"
            );
        }
        assert_eq!((r.handles.len(), r.tunnels.len()), (g, g), "{name}");
        for l in r.handles.iter().chain(&r.tunnels) {
            assert_walks_on_edges(name, &mesh, l);
        }
        // The independent checker agrees. Cup intersects itself, so its classes are not
        // defined, but the checker does not test embedding: it sees a self-intersection only
        // where one blocks a push-off or makes its linking and intersection numbers disagree,
        // and on cup neither happens, so it passes cup's loops too.
        let out = tempfile::tempdir().unwrap();
        let json = out.path().join("loops.json");
        let run = hantun(
            &[
                "loops",
                path.to_str().unwrap(),
                "-o",
                json.to_str().unwrap(),
                "-q",
            ],
            None,
        );
        assert!(
            run.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let check = hantun(
            &["verify", path.to_str().unwrap(), json.to_str().unwrap()],
            None,
        );
        assert_eq!(
            check.status.code(),
            Some(0),
            "{name}: verify says\n{}{}",
            String::from_utf8_lossy(&check.stdout),
            String::from_utf8_lossy(&check.stderr)
        );
        assert!(
            String::from_utf8_lossy(&check.stdout).contains("result: passed"),
            "{name}"
        );
    }
}

#[test]
fn output_is_byte_identical_at_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("plate.ply");
    let mut s = hantun_gen::plate(&GridParams::plate(3, 2));
    s.rotate(5);
    s.write_ply(std::fs::File::create(&mesh).unwrap(), false)
        .unwrap();
    let mut outputs = Vec::new();
    for threads in ["1", "2", "2"] {
        let out = dir.path().join(format!("loops{}.json", outputs.len()));
        let obj = dir.path().join(format!("loops{}.obj", outputs.len()));
        let r = hantun(
            &[
                "loops",
                mesh.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--obj",
                obj.to_str().unwrap(),
                "--threads",
                threads,
            ],
            None,
        );
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        assert!(String::from_utf8_lossy(&r.stderr).contains("6 handles"));
        outputs.push((std::fs::read(&out).unwrap(), std::fs::read(&obj).unwrap()));
    }
    assert!(outputs.windows(2).all(|w| w[0] == w[1]));
    let v: serde_json::Value = serde_json::from_slice(&outputs[0].0).unwrap();
    assert_eq!(v["format"], "hantun-loops/1");
    assert_eq!(v["handles"].as_array().unwrap().len(), 6);
    let obj = String::from_utf8(outputs[0].1.clone()).unwrap();
    assert!(obj
        .lines()
        .filter(|l| l.starts_with("l "))
        .all(|l| l.split_whitespace().count() == 3));
}

#[test]
fn open_meshes_under_holes_error_and_non_manifold_meshes_are_refused_with_exit_2() {
    let dir = shared_meshes();
    let out = tempfile::tempdir().unwrap();
    for (name, words) in [
        ("bunny_scan_holes", "boundary"),
        ("lionstatue_open", "boundary"),
        ("dragon_vrip_res2_noisy", "non-manifold"),
    ] {
        let target = out.path().join("loops.json");
        let r = hantun(
            &[
                "loops",
                dir.join(format!("{name}.ply")).to_str().unwrap(),
                "-o",
                target.to_str().unwrap(),
                "--holes",
                "error",
            ],
            None,
        );
        assert_eq!(r.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(name) && err.contains(words), "{name}: {err}");
        assert!(!target.exists(), "{name}: no output on error");
    }
}

/// Voxel plates have known optimal loops: a bar's cross-section (handle) and a hole's
/// perimeter (tunnel). The tightened families must be within 5% of the optimal totals (the
/// original program is 23% and 28% over on tunnels at genus 25 and 64).
#[test]
fn voxel_plates_tighten_to_near_optimal_families() {
    for k in [3, 5, 8] {
        let p = hantun_gen::VoxPlateParams {
            k,
            ..Default::default()
        };
        for jitter in [0.0, 0.02] {
            let mut s = hantun_gen::voxplate(&p);
            if jitter > 0.0 {
                s.add_noise(jitter, 9);
            }
            let name = format!("voxplate k={k} jitter {jitter}");
            let r = find_loops(&mesh_of(&s), name.as_ref(), &LoopOptions::default()).unwrap();
            check_against_cores(&name, &s, &r);
            let h: f64 = r.handles.iter().map(|l| l.length).sum();
            let t: f64 = r.tunnels.iter().map(|l| l.length).sum();
            // Jitter changes lengths by a few percent at most; compare with the plain optima.
            let slack = if jitter > 0.0 { 1.05 * 1.03 } else { 1.05 };
            eprintln!(
                "{name}: handles {h} (optimal {}), tunnels {t} (optimal {})",
                p.optimal_handle_total(),
                p.optimal_tunnel_total()
            );
            assert!(
                h <= slack * p.optimal_handle_total(),
                "{name}: handles {h} vs {}",
                p.optimal_handle_total()
            );
            assert!(
                t <= slack * p.optimal_tunnel_total(),
                "{name}: tunnels {t} vs {}",
                p.optimal_tunnel_total()
            );
            if jitter == 0.0 {
                assert!(
                    h >= p.optimal_handle_total() - 1e-9 && t >= p.optimal_tunnel_total() - 1e-9
                );
            }
        }
    }
}
