//! Unit tests of the orchestration: the checks, and the retries they trigger. The shapes and
//! their expected forms are tested from outside, in `tests/it/linking.rs`.

use super::*;
use hantun_gen::{GridParams, TorusParams};

/// Walks on the torus of `hantun_gen::torus`: a meridian, a longitude and their sum.
fn torus_walks(nu: u32, nv: u32) -> Vec<Vec<u32>> {
    let m: Vec<u32> = (0..nv).collect();
    let l: Vec<u32> = (0..nu).map(|i| i * nv).collect();
    let both = l.iter().chain(&m).copied().collect();
    vec![m, l, both]
}

fn default_attempts() -> Vec<(f64, V3)> {
    DIRECTIONS.iter().map(|&d| (REL_EPS, d)).collect()
}

#[test]
fn pushes_through_the_solid_are_caught_and_retried() {
    // Rings around the beams and around the holes of a plate whose beams are half a unit
    // thick (spacing 4, thickness 2 voxels of 1/4), with noise against exact ties. A push of
    // three times the faces' altitude (about 0.5) goes through a beam into the next hole.
    let p = GridParams::plate(2, 1);
    let mut s = hantun_gen::plate(&p);
    let at = |x: u32, y: u32, z: u32| {
        let q = [x as f64 / 4.0, y as f64 / 4.0, z as f64 / 4.0];
        s.positions.iter().position(|v| *v == q).unwrap() as u32
    };
    // Around the y-beam from x = x0, halfway along it (y = 3).
    let ring = |x0: u32| -> Vec<u32> {
        let r = [
            (0, 0),
            (1, 0),
            (2, 0),
            (2, 1),
            (2, 2),
            (1, 2),
            (0, 2),
            (0, 1),
        ];
        r.iter().map(|&(dx, z)| at(x0 + dx, 3, z)).collect()
    };
    // Around the hole x in (x0 + 2, x0 + 4), y in (2, 4), at z = 1.
    let hole = |x0: u32| -> Vec<u32> {
        let r = [
            (2, 2),
            (3, 2),
            (4, 2),
            (4, 3),
            (4, 4),
            (3, 4),
            (2, 4),
            (2, 3),
        ];
        r.iter().map(|&(dx, y)| at(x0 + dx, y, 1)).collect()
    };
    let walks = vec![ring(0), ring(4), ring(8), hole(0), hole(4)];
    s.add_noise(0.1, 5);
    let good = linking_numbers(&s.positions, &s.faces, &walks).unwrap();
    assert_eq!((good.stats.passes, good.stats.retried_pairs), (1, 0));
    // The hole rings link the beam rings between them pushed outward.
    assert_eq!(good.lk(3, 0).abs() + good.lk(3, 1).abs(), 2);
    let wild = [(3.0, DIRECTIONS[0])];
    let err = linking_numbers_with(
        (&s.positions).into(),
        Faces::Triangles(&s.faces),
        &walks,
        &wild,
        &Store::in_memory(),
    )
    .unwrap_err();
    assert!(
        matches!(&err, Error::Forms(msg) if msg.contains("but the intersection number is")),
        "{err}"
    );
    let mut attempts = wild.to_vec();
    attempts.extend(default_attempts());
    let retried = linking_numbers_with(
        (&s.positions).into(),
        Faces::Triangles(&s.faces),
        &walks,
        &attempts,
        &Store::in_memory(),
    )
    .unwrap();
    assert_eq!(retried.stats.passes, 2);
    assert!(retried.stats.retried_pairs > 0);
    assert_eq!(retried.lk, good.lk);
    assert_eq!(retried.forms().unwrap(), good.forms().unwrap());
}

#[test]
fn every_direction_and_a_smaller_push_give_the_same_numbers() {
    let p = TorusParams {
        nu: 16,
        nv: 8,
        ..TorusParams::default()
    };
    let s = hantun_gen::torus(&p);
    let walks = torus_walks(p.nu, p.nv);
    let want = linking_numbers(&s.positions, &s.faces, &walks).unwrap();
    for &d in &DIRECTIONS {
        for rel in [REL_EPS, REL_EPS * EPS_SHRINK, 1e-2] {
            let n = linking_numbers_with(
                (&s.positions).into(),
                Faces::Triangles(&s.faces),
                &walks,
                &[(rel, d)],
                &Store::in_memory(),
            )
            .unwrap();
            assert_eq!(
                (n.lk.clone(), n.intersection.clone()),
                (want.lk.clone(), want.intersection.clone())
            );
        }
    }
    // Axis directions make the torus' rings project onto lines: degenerate, but either exact
    // or reported, never wrong.
    for d in [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]] {
        let mut attempts = vec![(REL_EPS, d)];
        attempts.extend(default_attempts());
        let n = linking_numbers_with(
            (&s.positions).into(),
            Faces::Triangles(&s.faces),
            &walks,
            &attempts,
            &Store::in_memory(),
        )
        .unwrap();
        assert_eq!(n.lk, want.lk);
    }
}

#[test]
fn broken_counts_fail_the_mod_2_checks() {
    let p = TorusParams {
        nu: 12,
        nv: 6,
        ..TorusParams::default()
    };
    let s = hantun_gen::torus(&p);
    let walks = torus_walks(p.nu, p.nv);
    let good = linking_numbers(&s.positions, &s.faces, &walks).unwrap();
    assert!(good.forms().is_ok());
    // One count off by one breaks plus[i][j] = minus[j][i].
    let mut bad = good.clone();
    bad.under[1] += 1;
    let err = bad.forms().unwrap_err().to_string();
    assert!(
        err.contains("cycles 0 and 1") || err.contains("cycles 1 and 0"),
        "{err}"
    );
    // Both counts off by one break plus + minus = intersection.
    let mut bad = good.clone();
    bad.lk[2] += 1;
    bad.under[2] += 1;
    assert!(bad.forms().is_err());
    let mut bad = good;
    bad.intersection[4] += 1;
    assert!(bad.forms().is_err());
}

#[test]
fn spilled_tables_give_the_same_numbers() {
    // A store with no heap share: the crossings and the edge table live in spill files.
    let t = hantun_gen::torus(&TorusParams {
        nu: 16,
        nv: 8,
        ..TorusParams::default()
    });
    let tw = torus_walks(16, 8);
    let want = linking_numbers(&t.positions, &t.faces, &tw).unwrap();
    let store = Store::bounded(0, None).unwrap();
    let got = linking_numbers_in(
        (&t.positions).into(),
        Faces::Triangles(&t.faces),
        &tw,
        &store,
    )
    .unwrap();
    assert!(store.stats().spilled > 0, "nothing spilled");
    assert_eq!(
        (&got.lk, &got.intersection, &got.under),
        (&want.lk, &want.intersection, &want.under)
    );
    let blocked = linking_numbers_blocked(
        (&t.positions).into(),
        Faces::Triangles(&t.faces),
        &tw,
        1,
        &store,
    )
    .unwrap();
    assert_eq!(blocked.lk, want.lk);
}
