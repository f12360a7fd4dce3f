//! The linking forms against independent ground truth: walks built by hand on generated
//! shapes (tori, a trefoil tube, plates, lattices) with known classes, the shapes' core
//! curves (a loop is a handle or null iff it links no exterior core, mod 2; a tunnel or null
//! iff it links no interior core), and `hantun_gen::check::linking_number`, an exact
//! crossing count that shares no code with hantun.

use std::collections::{HashMap, HashSet, VecDeque};
use std::time::Instant;

use hantun::linking::{self, z2, BitMatrix, LinkingForms, LinkingNumbers};
use hantun_gen::{check, GridParams, KnotParams, Shape, TorusParams};

/// The vertex positions of a walk, as a closed polyline.
fn polyline(s: &Shape, walk: &[u32]) -> Vec<[f64; 3]> {
    walk.iter().map(|&v| s.positions[v as usize]).collect()
}

/// Asserts that consecutive vertices of every walk (and the last and the first) are joined
/// by an edge of the mesh, so that a failure below is never a broken test walk.
fn assert_walks_on_mesh(s: &Shape, walks: &[Vec<u32>]) {
    let mut edges = HashSet::new();
    for f in &s.faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    for (c, w) in walks.iter().enumerate() {
        for k in 0..w.len() {
            let (a, b) = (w[k], w[(k + 1) % w.len()]);
            assert!(
                a == b || edges.contains(&(a.min(b), a.max(b))),
                "{}: walk {c} step {k}: {a} -> {b} is not an edge",
                s.name
            );
        }
    }
}

/// Handle-or-null and tunnel-or-null from the core curves alone.
fn classify(s: &Shape, walk: &[u32]) -> (bool, bool) {
    let p = polyline(s, walk);
    let even = |cores: &[Vec<[f64; 3]>]| {
        cores
            .iter()
            .all(|c| check::linking_number(&p, c).rem_euclid(2) == 0)
    };
    (even(&s.exterior), even(&s.interior))
}

/// `Lk(a, b+)` for every pair of walks from the core curves alone, over the integers: `a`
/// pushed into the interior is homologous there to `sum_i Lk(a, exterior_i) interior_i`
/// (the cores are dual bases, `Lk(interior_i, exterior_j) = delta_ij`), so
/// `Lk(a, b+) = sum_i Lk(a, exterior_i) Lk(interior_i, b)`.
fn oracle_lk(s: &Shape, walks: &[Vec<u32>]) -> Vec<i64> {
    let polys: Vec<_> = walks.iter().map(|w| polyline(s, w)).collect();
    let ext: Vec<Vec<i64>> = polys
        .iter()
        .map(|p| {
            s.exterior
                .iter()
                .map(|c| check::linking_number(p, c))
                .collect()
        })
        .collect();
    let int: Vec<Vec<i64>> = polys
        .iter()
        .map(|p| {
            s.interior
                .iter()
                .map(|c| check::linking_number(c, p))
                .collect()
        })
        .collect();
    let m = walks.len();
    let mut out = vec![0; m * m];
    for a in 0..m {
        for b in 0..m {
            out[a * m + b] = ext[a].iter().zip(&int[b]).map(|(x, y)| x * y).sum();
        }
    }
    out
}

fn numbers(s: &Shape, walks: &[Vec<u32>]) -> LinkingNumbers {
    linking::linking_numbers(&s.positions, &s.faces, walks)
        .unwrap_or_else(|e| panic!("{}: {e}", s.name))
}

/// Checks every integer linking number against the core curves, the integer identities and,
/// with `oracle`, every linking number against the oracle applied to the pushed curves
/// themselves, and that the pushed curves are on their sides.
fn check_numbers(s: &Shape, walks: &[Vec<u32>], n: &LinkingNumbers, oracle: bool) {
    let m = walks.len();
    let want = oracle_lk(s, walks);
    for i in 0..m {
        for j in 0..m {
            assert_eq!(
                n.lk(i, j),
                want[i * m + j],
                "{}: Lk(c{i}, c{j}+) against the core curves",
                s.name
            );
        }
    }
    for i in 0..m {
        assert_eq!(n.intersection(i, i), 0);
        for j in 0..m {
            assert_eq!(n.intersection(i, j), -n.intersection(j, i));
            assert_eq!(
                n.lk(i, j) - n.lk(j, i),
                n.intersection(j, i),
                "{}: Lk(c{i}, c{j}+) - Lk(c{i}, c{j}-)",
                s.name
            );
        }
    }
    if !oracle {
        return;
    }
    let pushes = linking::push_offs(&s.positions, &s.faces, walks).unwrap();
    for i in 0..m {
        for j in 0..m {
            assert_eq!(
                n.lk(i, j),
                check::linking_number(&pushes[i].minus, &pushes[j].plus),
                "{}: Lk(c{i}-, c{j}+) against the oracle",
                s.name
            );
        }
        for (k, side) in [(&pushes[i].plus, false), (&pushes[i].minus, true)] {
            if !k.is_empty() {
                assert!(
                    !check::polyline_hits_surface(&s.positions, &s.faces, k),
                    "{}: push-off of c{i} touches the surface",
                    s.name
                );
                assert_eq!(
                    check::point_inside(&s.positions, &s.faces, k[0]),
                    side,
                    "{}: push-off of c{i} on the wrong side",
                    s.name
                );
            }
        }
    }
}

fn row_is_zero(m: &BitMatrix, i: usize) -> bool {
    m.row(i).is_zero()
}

// ---------------------------------------------------------------------------------------
// Tori and the trefoil tube: ring (i, j) is vertex i * sides + j (tools/gen/src/tube.rs).

struct Tube {
    rings: u32,
    sides: u32,
}

impl Tube {
    fn id(&self, i: i64, j: i64) -> u32 {
        let (n, m) = (self.rings as i64, self.sides as i64);
        (i.rem_euclid(n) * m + j.rem_euclid(m)) as u32
    }
    /// Around the tube at ring `i` (a meridian), turning with increasing `j`.
    fn meridian(&self, i: i64) -> Vec<u32> {
        (0..self.sides as i64).map(|j| self.id(i, j)).collect()
    }
    /// Along the tube at side `j` (a longitude), with increasing `i`.
    fn longitude(&self, j: i64) -> Vec<u32> {
        (0..self.rings as i64).map(|i| self.id(i, j)).collect()
    }
}

#[test]
fn torus_meridian_is_a_handle_and_longitude_a_tunnel() {
    let p = TorusParams {
        nu: 24,
        nv: 12,
        ..TorusParams::default()
    };
    let s = hantun_gen::torus(&p);
    let t = Tube {
        rings: p.nu,
        sides: p.nv,
    };
    let m = t.meridian(0);
    let l = t.longitude(0);
    // The meridian at another ring, and zigzagging between rings 3 and 4 along diagonals.
    let shifted = t.meridian(7);
    let zigzag: Vec<u32> = (0..12)
        .step_by(2)
        .flat_map(|j| [t.id(3, j), t.id(4, j + 1), t.id(4, j + 2)])
        .collect();
    // A spur from (0, 4) into the next rings and back, and one across the closing step.
    let mut spur = m.clone();
    spur.splice(5..5, [t.id(1, 4), t.id(2, 4), t.id(1, 4), t.id(0, 4)]);
    let mut spur_end = vec![t.id(-1, 0)];
    spur_end.extend(&m);
    spur_end.push(t.id(0, 0));
    let twice: Vec<u32> = m.iter().chain(&m).copied().collect();
    let l_shifted = t.longitude(5);
    let l_reversed: Vec<u32> = l.iter().rev().copied().collect();
    // m + l as one walk: along l back to its start, then once around m.
    let both: Vec<u32> = l.iter().chain(&m).copied().collect();
    let walks = vec![
        m, l, shifted, zigzag, spur, spur_end, twice, l_shifted, l_reversed, both,
    ];
    let (mi, li, twice_i, both_i) = (0, 1, 6, 9);
    assert_walks_on_mesh(&s, &walks);
    let n = numbers(&s, &walks);
    check_numbers(&s, &walks, &n, true);
    let f = linking::linking_forms(&s.positions, &s.faces, &walks).unwrap();
    // The forms mod 2 against the core curves alone: plus[i][j] = Lk(c_i, c_j+),
    // minus[i][j] = Lk(c_i, c_j-) = Lk(c_j, c_i+), and their sum is the intersection form.
    let want = oracle_lk(&s, &walks);
    let odd = |x: i64| x.rem_euclid(2) == 1;
    let k = walks.len();
    for i in 0..k {
        for j in 0..k {
            let (ij, ji) = (want[i * k + j], want[j * k + i]);
            assert_eq!(f.plus.get(i, j), odd(ij), "plus[{i}][{j}]");
            assert_eq!(f.minus.get(i, j), odd(ji), "minus[{i}][{j}]");
            assert_eq!(
                f.intersection.get(i, j),
                odd(ij - ji),
                "intersection[{i}][{j}]"
            );
        }
    }

    for i in [0, 2, 3, 4, 5] {
        assert!(
            row_is_zero(&f.plus, i),
            "walk {i} is a handle: {:?}",
            f.plus
        );
        assert!(!row_is_zero(&f.minus, i), "walk {i} is not a tunnel");
        assert!(f.intersection.get(i, li));
    }
    for i in [1, 7, 8] {
        assert!(
            row_is_zero(&f.minus, i),
            "walk {i} is a tunnel: {:?}",
            f.minus
        );
        assert!(!row_is_zero(&f.plus, i));
        assert!(f.intersection.get(i, mi));
    }
    // The meridian twice is the zero class.
    for g in [&f.plus, &f.minus, &f.intersection] {
        assert!(row_is_zero(g, twice_i));
        assert!(g.transpose().row(twice_i).is_zero());
    }
    assert!(!row_is_zero(&f.plus, both_i) && !row_is_zero(&f.minus, both_i));
    // Integers: a handle pushed in links nothing; the longitude links the meridian once,
    // with opposite signs for opposite orientations; the flat longitude has self-linking 0.
    assert_eq!(n.lk(mi, li), 0);
    assert_eq!(n.lk(li, mi).abs(), 1);
    assert_eq!(n.lk(8, mi), -n.lk(li, mi));
    assert_eq!(n.lk(li, li), 0);
    assert_eq!(n.lk(twice_i, li), 2 * n.lk(mi, li));
    assert_eq!(n.lk(li, twice_i), 2 * n.lk(li, mi));
    // The meridian runs along +v and the longitude along +u, and the quads (i, j), (i, j+1),
    // (i+1, j+1), (i+1, j) are counterclockwise from outside, so the outward normal is
    // +v x +u: (meridian, longitude, normal) is right-handed.
    assert_eq!(n.intersection(mi, li), 1);
    assert_eq!(n.lk(li, mi), 1);
    // The self-linking of the core's parallel is the oracle's Lk(core, l).
    assert_eq!(
        n.lk(li, li),
        check::linking_number(&s.interior[0], &polyline(&s, &walks[li]))
    );
}

#[test]
fn trefoil_longitude_framing_and_tunnel_combinations() {
    let p = KnotParams {
        segments: 128,
        sides: 8,
        ..KnotParams::default()
    };
    let s = hantun_gen::knot(&p);
    let t = Tube {
        rings: p.segments,
        sides: p.sides,
    };
    let j0 = 3;
    let m = t.meridian(0);
    let l = t.longitude(j0);
    // w_k = l + k m: along l, then k times around the meridian through (0, j0).
    let around = |k: i64| -> Vec<u32> {
        let ring: Vec<u32> = (0..p.sides as i64).map(|j| t.id(0, j0 + j)).collect();
        let once: Vec<u32> = if k >= 0 {
            ring
        } else {
            std::iter::once(ring[0])
                .chain(ring[1..].iter().rev().copied())
                .collect()
        };
        (0..k.unsigned_abs()).flat_map(|_| once.clone()).collect()
    };
    let ks: Vec<i64> = (-4..=4).collect();
    let mut walks = vec![m.clone(), l.clone()];
    for &k in &ks {
        let mut w = l.clone();
        w.extend(around(k));
        walks.push(w);
    }
    assert_walks_on_mesh(&s, &walks);
    let n = numbers(&s, &walks);
    check_numbers(&s, &walks, &n, false);
    let f = n.forms().unwrap();
    let (mi, li) = (0, 1);
    // The meridian is a handle.
    assert!(row_is_zero(&f.plus, mi));
    assert_eq!(n.lk(mi, mi), 0);
    // The longitude's self-linking is its framing: Lk(core, l) by the oracle, on the walk
    // itself (no push-off involved).
    let framing = check::linking_number(&s.interior[0], &polyline(&s, &l));
    assert_eq!(n.lk(li, li), framing);
    let pushes = linking::push_offs(&s.positions, &s.faces, &walks[..2]).unwrap();
    assert_eq!(
        check::linking_number(&pushes[1].minus, &pushes[1].plus),
        framing,
        "the oracle on the pushed longitudes"
    );
    println!("trefoil tube longitude at side {j0}: framing {framing}");
    let cross = n.lk(li, mi) + n.lk(mi, li);
    assert_eq!(cross.abs(), 1);
    let mut tunnels = 0;
    for (x, &k) in ks.iter().enumerate() {
        let w = 2 + x;
        // Bilinearity over the integers, against the direct computation.
        let self_lk = n.lk(w, w);
        assert_eq!(
            self_lk,
            framing + k * cross + k * k * n.lk(mi, mi),
            "k = {k}"
        );
        assert_eq!(
            self_lk,
            check::linking_number(&s.interior[0], &polyline(&s, &walks[w])),
            "k = {k}"
        );
        // A tunnel exactly when the self-linking is even (H1(M) is spanned by m and l).
        let is_tunnel = !f.minus.get(w, mi) && !f.minus.get(w, li);
        assert_eq!(is_tunnel, self_lk % 2 == 0, "k = {k}");
        tunnels += is_tunnel as usize;
        assert_eq!(
            is_tunnel,
            classify(&s, &walks[w]).1,
            "k = {k}: the core curves agree"
        );
    }
    assert!(tunnels == 4 || tunnels == 5, "{tunnels}");
}

// ---------------------------------------------------------------------------------------
// Plates and lattices: voxel surfaces with vertices at lattice points / spacing
// (tools/gen/src/grid.rs).

/// Walks on a grid shape, built from lattice coordinates.
struct Voxels<'a> {
    shape: &'a Shape,
    p: GridParams,
    ids: HashMap<[i64; 3], u32>,
}

impl<'a> Voxels<'a> {
    fn new(shape: &'a Shape, p: GridParams) -> Self {
        let s = p.spacing as f64;
        let ids = shape
            .positions
            .iter()
            .enumerate()
            .map(|(v, q)| (q.map(|c| (c * s).round() as i64), v as u32))
            .collect();
        Voxels { shape, p, ids }
    }

    fn vertex(&self, q: [i64; 3]) -> u32 {
        *self
            .ids
            .get(&q)
            .unwrap_or_else(|| panic!("{}: no vertex at lattice point {q:?}", self.shape.name))
    }

    /// The lattice points around the rectangle `[u0, u1] x [v0, v1]` in the plane where axis
    /// `n` is `w`, counterclockwise about `+n`.
    fn rectangle(&self, n: usize, w: i64, u0: i64, u1: i64, v0: i64, v1: i64) -> Vec<u32> {
        let (u, v) = ((n + 1) % 3, (n + 2) % 3);
        let mut pts = Vec::new();
        let mut at = |a: i64, b: i64| {
            let mut q = [0; 3];
            q[n] = w;
            q[u] = a;
            q[v] = b;
            pts.push(self.vertex(q));
        };
        for a in u0..u1 {
            at(a, v0);
        }
        for b in v0..v1 {
            at(u1, b);
        }
        for a in (u0 + 1..=u1).rev() {
            at(a, v1);
        }
        for b in (v0 + 1..=v1).rev() {
            at(u0, b);
        }
        pts
    }

    /// Around the beam along axis `n` from node `b`, halfway along it: a handle.
    fn beam_ring(&self, n: usize, b: [i64; 3]) -> Vec<u32> {
        let (s, t) = (self.p.spacing as i64, self.p.thickness as i64);
        let (u, v) = ((n + 1) % 3, (n + 2) % 3);
        let w = b[n] * s + t + (s - t) / 2;
        self.rectangle(n, w, b[u] * s, b[u] * s + t, b[v] * s, b[v] * s + t)
    }

    /// Around the inner walls of the hole through the cell face with normal axis `n` at node
    /// level `b[n]` and lower corner node `b`, at mid-thickness: a tunnel.
    fn hole_ring(&self, n: usize, b: [i64; 3]) -> Vec<u32> {
        let (s, t) = (self.p.spacing as i64, self.p.thickness as i64);
        let (u, v) = ((n + 1) % 3, (n + 2) % 3);
        let w = b[n] * s + t / 2;
        self.rectangle(
            n,
            w,
            b[u] * s + t,
            (b[u] + 1) * s,
            b[v] * s + t,
            (b[v] + 1) * s,
        )
    }

    /// All beam rings and all hole rings: a spanning set of H1(M).
    fn spanning_set(&self) -> (Vec<Vec<u32>>, usize) {
        let dims = [self.p.a as i64, self.p.b as i64, self.p.c as i64];
        let mut beams = Vec::new();
        let mut holes = Vec::new();
        for i in 0..=dims[0] {
            for j in 0..=dims[1] {
                for k in 0..=dims[2] {
                    let b = [i, j, k];
                    for n in 0..3 {
                        if b[n] < dims[n] {
                            beams.push(self.beam_ring(n, b));
                        }
                        let (u, v) = ((n + 1) % 3, (n + 2) % 3);
                        if b[u] < dims[u] && b[v] < dims[v] {
                            holes.push(self.hole_ring(n, b));
                        }
                    }
                }
            }
        }
        let handles = beams.len();
        beams.extend(holes);
        (beams, handles)
    }
}

/// A closed walk through `count` random vertices joined by shortest paths (with the
/// backtracks that joining them makes).
fn random_walk(s: &Shape, seed: u64, count: usize) -> Vec<u32> {
    let n = s.positions.len();
    let mut adj = vec![Vec::new(); n];
    for f in &s.faces {
        for k in 0..3 {
            adj[f[k] as usize].push(f[(k + 1) % 3]);
        }
    }
    let mut state = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut pick = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as u32
    };
    let stops: Vec<u32> = (0..count).map(|_| pick()).collect();
    let mut walk = Vec::new();
    for k in 0..count {
        let (a, b) = (stops[k], stops[(k + 1) % count]);
        // Breadth-first search from b, then follow parents from a to b.
        let mut parent = vec![u32::MAX; n];
        parent[b as usize] = b;
        let mut queue = VecDeque::from([b]);
        while let Some(x) = queue.pop_front() {
            if x == a {
                break;
            }
            for &y in &adj[x as usize] {
                if parent[y as usize] == u32::MAX {
                    parent[y as usize] = x;
                    queue.push_back(y);
                }
            }
        }
        let mut x = a;
        while x != b {
            walk.push(x);
            x = parent[x as usize];
        }
    }
    walk
}

/// The forms of the spanning set plus random walks against the core curves, and rank checks.
fn check_grid_shape(s: &Shape, p: GridParams, randoms: usize, oracle: bool) -> LinkingForms {
    let vox = Voxels::new(s, p);
    let (mut walks, handles) = vox.spanning_set();
    let spanning = walks.len();
    for r in 0..randoms {
        walks.push(random_walk(s, 1000 + r as u64, 3 + r % 3));
    }
    assert_walks_on_mesh(s, &walks);
    let n = numbers(s, &walks);
    check_numbers(s, &walks, &n, oracle);
    let f = n.forms().unwrap();
    let g = s.genus as usize;
    let cols: Vec<usize> = (0..spanning).collect();
    let span = |m: &BitMatrix| m.submatrix(&cols, &cols);
    assert_eq!(
        z2::rank(&span(&f.intersection)),
        2 * g,
        "{}: the set spans H1(M)",
        s.name
    );
    assert_eq!(z2::rank(&span(&f.plus)), g, "{}", s.name);
    assert_eq!(z2::rank(&span(&f.minus)), g, "{}", s.name);
    let mut kinds = [0usize; 4];
    for (i, w) in walks.iter().enumerate() {
        let (handle, tunnel) = classify(s, w);
        let plus_zero = f.plus.submatrix(&[i], &cols).is_zero();
        let minus_zero = f.minus.submatrix(&[i], &cols).is_zero();
        assert_eq!(plus_zero, handle, "{}: walk {i}: handle or null", s.name);
        assert_eq!(minus_zero, tunnel, "{}: walk {i}: tunnel or null", s.name);
        if i < spanning {
            assert_eq!(
                (handle, tunnel),
                (i < handles, i >= handles),
                "{}: ring {i}",
                s.name
            );
        }
        kinds[handle as usize * 2 + tunnel as usize] += 1;
    }
    println!(
        "{}: {} walks ({} random); neither/tunnel/handle/null: {kinds:?}",
        s.name,
        walks.len(),
        randoms
    );
    f
}

#[test]
fn plates_against_their_core_curves() {
    for (a, b) in [(3, 1), (2, 2)] {
        let p = GridParams::plate(a, b);
        let s = hantun_gen::plate(&p);
        check_grid_shape(&s, p, 8, a * b <= 3);
    }
}

#[test]
fn lattice_against_its_core_curves() {
    let p = GridParams::lattice(2, 1, 1);
    let s = hantun_gen::lattice(&p);
    check_grid_shape(&s, p, 10, false);
}

#[test]
fn rotation_and_noise_do_not_change_the_forms() {
    let p = GridParams::lattice(1, 1, 1);
    let plain = hantun_gen::lattice(&p);
    let (mut walks, _) = Voxels::new(&plain, p).spanning_set();
    walks.push(random_walk(&plain, 5, 4));
    walks.push(random_walk(&plain, 6, 3));
    let want = linking::linking_forms(&plain.positions, &plain.faces, &walks).unwrap();
    let want_lk = numbers(&plain, &walks);
    let mut rotated = plain.clone();
    rotated.rotate(7);
    let mut noisy = rotated.clone();
    noisy.add_noise(0.1, 11);
    let mut noisy_plain = plain.clone();
    noisy_plain.add_noise(0.1, 12);
    for s in [&rotated, &noisy, &noisy_plain] {
        let n = numbers(s, &walks);
        check_numbers(s, &walks, &n, false);
        assert_eq!(n.forms().unwrap(), want);
        // Integer linking numbers are isotopy invariants too.
        assert_eq!(n.lk, want_lk.lk);
        assert_eq!(n.intersection, want_lk.intersection);
    }
    // The same for the knot.
    let kp = KnotParams {
        segments: 96,
        sides: 6,
        ..KnotParams::default()
    };
    let knot = hantun_gen::knot(&kp);
    let t = Tube {
        rings: kp.segments,
        sides: kp.sides,
    };
    let walks = vec![t.meridian(10), t.longitude(2), random_walk(&knot, 3, 4)];
    let want = numbers(&knot, &walks);
    let mut moved = knot.clone();
    moved.rotate(3);
    moved.add_noise(0.1, 4);
    let n = numbers(&moved, &walks);
    check_numbers(&moved, &walks, &n, false);
    assert_eq!((n.lk, n.intersection), (want.lk, want.intersection));
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let p = GridParams::plate(3, 2);
    let s = hantun_gen::plate(&p);
    let (mut walks, _) = Voxels::new(&s, p).spanning_set();
    walks.push(random_walk(&s, 9, 5));
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| numbers(&s, &walks))
    };
    let one = run(1);
    for t in [2, 3, 8] {
        let other = run(t);
        assert_eq!(other.lk, one.lk);
        assert_eq!(other.intersection, one.intersection);
    }
}

#[test]
fn bad_walks_are_errors() {
    let s = hantun_gen::torus(&TorusParams {
        nu: 8,
        nv: 6,
        ..TorusParams::default()
    });
    let t = Tube { rings: 8, sides: 6 };
    let run = |walks: &[Vec<u32>]| {
        linking::linking_forms(&s.positions, &s.faces, walks)
            .unwrap_err()
            .to_string()
    };
    // Vertices (0, 0) and (0, 3) are not adjacent.
    let err = run(&[t.meridian(0), vec![t.id(0, 0), t.id(0, 3), t.id(1, 3)]]);
    assert!(
        err.contains("cycle 1") && err.contains("not joined"),
        "{err}"
    );
    let err = run(&[vec![0, 1, 99]]);
    assert!(err.contains("vertex 99"), "{err}");
    // An open mesh.
    let open = &s.faces[1..];
    let err = linking::linking_forms(&s.positions, open, &[t.meridian(0)]);
    assert!(err.is_err());
    // Empty input and zero classes are fine.
    let f = linking::linking_forms(&s.positions, &s.faces, &[]).unwrap();
    assert_eq!(f.plus.rows(), 0);
    let f = linking::linking_forms(&s.positions, &s.faces, &[vec![], vec![3, 4, 3]]).unwrap();
    assert!(f.plus.is_zero() && f.minus.is_zero() && f.intersection.is_zero());
}

#[test]
fn performance_smoke_lattice() {
    // Genus 28 and 176 lattices with their spanning sets, beams 4 voxels thick.
    for dims in [(2, 2, 2), (4, 4, 4)] {
        let p = GridParams {
            spacing: 8,
            thickness: 4,
            ..GridParams::lattice(dims.0, dims.1, dims.2)
        };
        let s = hantun_gen::lattice(&p);
        let (walks, _) = Voxels::new(&s, p).spanning_set();
        let start = Instant::now();
        let n = numbers(&s, &walks);
        let f = n.forms().unwrap();
        let took = start.elapsed();
        let g = s.genus as usize;
        assert_eq!(z2::rank(&f.intersection), 2 * g);
        assert_eq!(z2::left_kernel(&f.plus).len(), walks.len() - g);
        println!(
            "lattice {dims:?} genus {g}: {} triangles, {} cycles, {} walk edges: {:.3} s ({:?})",
            s.faces.len(),
            walks.len(),
            n.stats.walk_edges,
            took.as_secs_f64(),
            n.stats
        );
    }
}

/// Fundamental cycles of breadth-first trees: from each of `roots` random roots, `per_root`
/// cycles `root -> a -> b -> root` along the tree, for random non-tree edges `(a, b)`. These
/// are long loops spread over the surface, like the cycles of a tree-cotree decomposition.
fn tree_cycles(s: &Shape, seed: u64, roots: usize, per_root: usize) -> Vec<Vec<u32>> {
    let n = s.positions.len();
    let mut adj = vec![Vec::new(); n];
    for f in &s.faces {
        for k in 0..3 {
            adj[f[k] as usize].push(f[(k + 1) % 3]);
        }
    }
    let mut state = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut pick = move |bound: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % bound as u64) as usize
    };
    let mut out = Vec::new();
    for _ in 0..roots {
        let root = pick(n) as u32;
        let mut parent = vec![u32::MAX; n];
        parent[root as usize] = root;
        let mut queue = VecDeque::from([root]);
        while let Some(x) = queue.pop_front() {
            for &y in &adj[x as usize] {
                if parent[y as usize] == u32::MAX {
                    parent[y as usize] = x;
                    queue.push_back(y);
                }
            }
        }
        let to_root = |mut x: u32| {
            let mut path = vec![x];
            while x != root {
                x = parent[x as usize];
                path.push(x);
            }
            path
        };
        let mut made = 0;
        while made < per_root {
            let a = pick(n) as u32;
            let b = adj[a as usize][pick(adj[a as usize].len())];
            if parent[a as usize] == b || parent[b as usize] == a {
                continue;
            }
            // root -> a, a -> b, b -> root.
            let mut walk: Vec<u32> = to_root(a).into_iter().rev().collect();
            walk.extend(to_root(b));
            walk.pop();
            out.push(walk);
            made += 1;
        }
    }
    out
}

/// Benchmarks: run with
/// `cargo test --test integration linking::performance_large -- --ignored --nocapture`.
/// Random closed walks through many stops on a genus 176 lattice (heavily overlapping: up to
/// a few walk edges per triangle), then fundamental cycles of breadth-first trees on a finer
/// lattice (spread out, each up to a few hundred edges).
#[test]
#[ignore = "a benchmark: about a minute"]
fn performance_large() {
    // The best of three runs: the machines this runs on are shared.
    let report = |s: &Shape, walks: &[Vec<u32>]| {
        let mut took = std::time::Duration::MAX;
        let mut n = None;
        for _ in 0..3 {
            let start = Instant::now();
            let run = numbers(s, walks);
            took = took.min(start.elapsed());
            n = Some(run);
        }
        let n = n.unwrap();
        let f = n.forms().unwrap();
        assert_eq!(f.plus.rows(), walks.len());
        println!(
            "lattice genus {}: {} triangles, {} cycles, {} walk edges: {:.3} s on {} threads ({:?})",
            s.genus,
            s.faces.len(),
            walks.len(),
            n.stats.walk_edges,
            took.as_secs_f64(),
            rayon::current_num_threads(),
            n.stats
        );
    };
    let p = GridParams {
        spacing: 16,
        thickness: 8,
        ..GridParams::lattice(4, 4, 4)
    };
    let s = hantun_gen::lattice(&p);
    let (spanning, _) = Voxels::new(&s, p).spanning_set();
    for (randoms, stops) in [(100, 12), (350, 20)] {
        let mut walks = spanning.clone();
        walks.truncate(352);
        walks.extend((0..randoms).map(|r| random_walk(&s, 77 + r as u64, stops)));
        report(&s, &walks);
    }
    for spacing in [32, 64] {
        let p = GridParams {
            spacing,
            thickness: spacing / 2,
            ..GridParams::lattice(4, 4, 4)
        };
        let s = hantun_gen::lattice(&p);
        let mut walks = tree_cycles(&s, 5, 8, 44);
        let (spanning, _) = Voxels::new(&s, p).spanning_set();
        walks.extend(spanning);
        report(&s, &walks);
    }
}
