//! `hantun render` and `hantun loops --ply`: the pictures show both families in every view,
//! hidden loop parts are not drawn in full color, the bytes do not depend on the thread
//! count, and the PLY view reads back with an independent parser (ply-rs).

use std::path::Path;

use hantun::render::{self, Axis, RenderOptions};
use hantun::schema::{ParsedLoops, HANDLE_COLOR, TUNNEL_COLOR};
use hantun::Mesh;
use hantun_gen::TorusParams;
use ply_rs::ply::{DefaultElement, Property};

use super::util::hantun;

/// A generated torus (about z, flat: the views circle z) written to `dir`, with its loops
/// computed by `hantun loops`; returns (mesh path, loops path).
fn torus_with_loops(dir: &Path) -> (String, String) {
    let shape = hantun_gen::torus(&TorusParams {
        nu: 48,
        nv: 24,
        ..Default::default()
    });
    let mesh = dir.join("torus.ply");
    let mut bytes = Vec::new();
    shape.write_ply(&mut bytes, false).unwrap();
    std::fs::write(&mesh, bytes).unwrap();
    let loops = dir.join("torus.json");
    let out = hantun(
        &[
            "loops",
            mesh.to_str().unwrap(),
            "-o",
            loops.to_str().unwrap(),
            "-q",
        ],
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        mesh.to_str().unwrap().to_string(),
        loops.to_str().unwrap().to_string(),
    )
}

fn decode(png_bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn near(p: &[u8], c: [u8; 3], tol: i32) -> bool {
    (0..3).all(|k| (p[k] as i32 - c[k] as i32).abs() <= tol)
}

/// Counts of (handle-colored, tunnel-colored, background, gray surface) pixels in the
/// rectangle `[x0, x1) x [y0, y1)`.
fn census((w, _, rgb): &(u32, u32, Vec<u8>), x0: u32, x1: u32, y0: u32, y1: u32) -> [usize; 4] {
    let mut n = [0; 4];
    for y in y0..y1 {
        for x in x0..x1 {
            let i = ((y * w + x) * 3) as usize;
            let p = &rgb[i..i + 3];
            if near(p, HANDLE_COLOR, 12) {
                n[0] += 1;
            } else if near(p, TUNNEL_COLOR, 12) {
                n[1] += 1;
            } else if p == [255, 255, 255] {
                n[2] += 1;
            } else {
                let (lo, hi) = (*p.iter().min().unwrap(), *p.iter().max().unwrap());
                if hi - lo <= 8 && hi < 250 && hi > 40 {
                    n[3] += 1;
                }
            }
        }
    }
    n
}

#[test]
fn every_view_of_a_torus_shows_handle_tunnel_surface_and_background() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, loops) = torus_with_loops(dir.path());
    let png_path = dir.path().join("view.png");
    let out = hantun(
        &[
            "render",
            &mesh,
            &loops,
            "-o",
            png_path.to_str().unwrap(),
            "--size",
            "600x220",
            "--views",
            "3",
        ],
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = decode(&std::fs::read(&png_path).unwrap());
    assert_eq!((img.0, img.1), (600, 220));
    // Three views in a row, each a third of the width; the legend is a strip at the bottom,
    // so the upper 180 rows are views only.
    for k in 0..3 {
        let [h, t, bg, surface] = census(&img, k * 200, (k + 1) * 200, 0, 180);
        assert!(h >= 5, "view {k}: {h} handle pixels");
        assert!(t >= 5, "view {k}: {t} tunnel pixels");
        assert!(bg >= 1000, "view {k}: {bg} background pixels");
        assert!(surface >= 1000, "view {k}: {surface} surface pixels");
    }
    // The legend's strip has dark text and both swatches.
    let [h, t, _, _] = census(&img, 0, 600, 200, 220);
    assert!(h > 0 && t > 0, "legend swatches: {h} {t}");
}

/// A square plate (two triangles, z = 0, 10 x 10) and two square loops of isolated
/// vertices: a handle 0.5 below the plate and a tunnel 0.5 above it.
fn plate_and_loops(with_plate: bool) -> (Mesh, ParsedLoops) {
    let mut positions = vec![
        [-5.0, -5.0, 0.0],
        [5.0, -5.0, 0.0],
        [5.0, 5.0, 0.0],
        [-5.0, 5.0, 0.0],
    ];
    for z in [-0.5, 0.5] {
        for (x, y) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            positions.push([x, y, z]);
        }
    }
    let triangles: Vec<[u32; 3]> = if with_plate {
        vec![[0, 1, 2], [0, 2, 3]]
    } else {
        // Nothing hides the handle; the plate's corners still frame the view the same.
        Vec::new()
    };
    let mesh = Mesh {
        positions: positions.into(),
        triangles: triangles.into(),
        polygons: 0,
    };
    let json = br#"{"handles": [{"component": 0, "vertices": [4, 5, 6, 7]}],
                    "tunnels": [{"component": 0, "vertices": [8, 9, 10, 11]}]}"#;
    let loops = ParsedLoops::parse(json, "l.json".as_ref()).unwrap();
    (mesh, loops)
}

#[test]
fn a_loop_behind_the_surface_is_dimmed_not_drawn_over_it() {
    let options = RenderOptions {
        width: 300,
        height: 300,
        views: 1,
        up: Some(Axis::Z),
        elevation: 60.0,
        legend: false,
    };
    let (mesh, loops) = plate_and_loops(true);
    let img = render::render(&mesh, &loops, &options).unwrap();
    let img = (img.width, img.height, img.rgb);
    let [h, t, _, _] = census(&img, 0, 300, 0, 300);
    assert_eq!(h, 0, "the handle under the plate is drawn in full color");
    assert!(t > 50, "the tunnel above the plate: {t} pixels");
    // The hidden handle still shows, faintly: orange-tinted pixels (red well above blue).
    let tinted = img
        .2
        .chunks(3)
        .filter(|p| p[0] as i32 - p[2] as i32 > 30 && !near(p, HANDLE_COLOR, 40))
        .count();
    assert!(tinted > 20, "{tinted} faint handle pixels");

    // Without the plate, the same handle is drawn in full color.
    let (mesh, loops) = plate_and_loops(false);
    let img = render::render(&mesh, &loops, &options).unwrap();
    let img = (img.width, img.height, img.rgb);
    let [h, _, _, _] = census(&img, 0, 300, 0, 300);
    assert!(h > 50, "{h} handle pixels without the plate");
}

#[test]
fn the_png_is_the_same_at_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, loops) = torus_with_loops(dir.path());
    let mesh = hantun::input::read_mesh(mesh.as_ref()).unwrap();
    let loops = ParsedLoops::read(loops.as_ref()).unwrap();
    let options = RenderOptions {
        width: 480,
        height: 180,
        views: 4,
        ..Default::default()
    };
    let at = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                render::render(&mesh, &loops, &options)
                    .unwrap()
                    .to_png()
                    .unwrap()
            })
    };
    let one = at(1);
    assert!(one == at(2), "the PNG differs between 1 and 2 threads");
    assert_eq!(decode(&one).0, 480);
}

#[test]
fn bad_inputs_and_options_exit_2_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, loops) = torus_with_loops(dir.path());
    let png_path = dir.path().join("v.png");
    let png = png_path.to_str().unwrap();
    let bad_loops = dir.path().join("bad.json");
    std::fs::write(&bad_loops, "{\"handles\": [").unwrap();
    let far = dir.path().join("far.json");
    std::fs::write(
        &far,
        r#"{"handles": [{"component": 0, "vertices": [1, 2, 999999]}], "tunnels": []}"#,
    )
    .unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["render", "nope.ply", &loops, "-o", png], "nope.ply"),
        (
            vec!["render", &mesh, bad_loops.to_str().unwrap(), "-o", png],
            "bad.json",
        ),
        (
            vec!["render", &mesh, far.to_str().unwrap(), "-o", png],
            "999999",
        ),
        (
            vec!["render", &mesh, &loops, "-o", png, "--size", "12x"],
            "--size",
        ),
        (
            vec!["render", &mesh, &loops, "-o", png, "--views", "0"],
            "views",
        ),
        (vec!["render", &mesh, &loops, "-o", &mesh], "refusing"),
    ];
    for (args, needle) in cases {
        let out = hantun(&args, None);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    assert!(
        !png_path.exists(),
        "no picture is left behind by a failed run"
    );
}

#[test]
fn loops_ply_has_the_mesh_plain_edges_and_their_families_beside_them() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, _) = torus_with_loops(dir.path());
    let json = dir.path().join("l.json");
    let ply = dir.path().join("l.ply");
    let out = hantun(
        &[
            "loops",
            &mesh,
            "-o",
            json.to_str().unwrap(),
            "--ply",
            ply.to_str().unwrap(),
            "-q",
        ],
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let parsed = ply_rs::parser::Parser::<DefaultElement>::new()
        .read_ply(&mut std::fs::File::open(&ply).unwrap())
        .unwrap();
    assert_eq!(
        parsed.header.encoding,
        ply_rs::ply::Encoding::BinaryLittleEndian
    );
    let input = hantun::input::read_mesh(mesh.as_ref()).unwrap();
    assert_eq!(parsed.payload["vertex"].len(), input.positions.len());
    assert_eq!(parsed.payload["face"].len(), input.triangles.len());
    let p0 = &parsed.payload["vertex"][0];
    assert_eq!(p0["x"], Property::Float(input.positions[0][0] as f32));
    // The expected edges, from the JSON: consecutive vertices, and last to first.
    let mut expected = Vec::new();
    for (family, (key, color)) in [("handles", HANDLE_COLOR), ("tunnels", TUNNEL_COLOR)]
        .into_iter()
        .enumerate()
    {
        for (i, l) in v[key].as_array().unwrap().iter().enumerate() {
            let w: Vec<i32> = l["vertices"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_i64().unwrap() as i32)
                .collect();
            for k in 0..w.len() {
                expected.push((w[k], w[(k + 1) % w.len()], family as u8, i as i32, color));
            }
        }
    }
    let edges = &parsed.payload["edge"];
    let info = &parsed.payload["loop_edge"];
    assert_eq!(edges.len(), expected.len());
    assert_eq!(info.len(), expected.len());
    assert!(expected.len() >= 2 * 3);
    // trimesh reads `edge` as an (n, 2) array: it must hold the two indices and nothing else.
    assert!(edges.iter().all(|e| e.len() == 2));
    for ((e, x), (a, b, family, i, c)) in edges.iter().zip(info).zip(&expected) {
        assert_eq!(e["vertex1"], Property::Int(*a));
        assert_eq!(e["vertex2"], Property::Int(*b));
        assert_eq!(x["family"], Property::UChar(*family));
        assert_eq!(x["loop"], Property::Int(*i));
        assert_eq!(
            [&x["red"], &x["green"], &x["blue"]],
            [
                &Property::UChar(c[0]),
                &Property::UChar(c[1]),
                &Property::UChar(c[2])
            ]
        );
    }
}
