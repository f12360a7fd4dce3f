//! The fast path: every component at once, in sweep positions from the start, when the
//! whole mesh is closed, manifold and consistently oriented ([`extract_all_consistent`]).

use crate::mesh::{CompactMesh, Mesh, Points, Positions, VertexId};
use crate::storage::{sort, Array, Store};

use super::coords::Coords;
use super::orient::{
    height_along, lowest_inward, orient_outward_rings, reverse_rings, ring_faces, volume,
};
use super::rings::{chain, components_in_sweep_order, join_lower, FirstFaces};
use super::{height_key, Surface};

/// The fast path of [`Surface::extract_all`]: every component at once when each is closed,
/// manifold and consistently oriented, with the components found on the way; `None` when one
/// is not (the caller then takes the general path, which names the offending element or
/// re-orients).
///
/// Everything is built in sweep positions straight away, so that the large arrays are written
/// front to back or within a window that moves up with the sweep: one sweep order for all
/// vertices (a bucket sort of (height, id) records by height, then a sort of each bucket in
/// cache), whose restriction to a component is that component's order; the faces bucketed by
/// the block of their lowest vertex; the rotation-system pairs of each bucket, whose vertices
/// all lie within a level set's width of the block; the rings, chained vertex by vertex; the
/// components, by a union-find over the rings in sweep order as they are chained.
/// Scattering into sweep order from the input order instead costs a cache miss per half-edge
/// on a 20M-triangle mesh, and a union-find in input order one per face.
pub(super) fn extract_all_consistent(mesh: &Mesh, direction: [f64; 3]) -> Option<Vec<Surface>> {
    extract_consistent_in(
        (&mesh.positions).into(),
        Faces::Borrowed(&mesh.triangles),
        None,
        mesh.positions.store(),
        direction,
    )
    .ok()
}

/// [`Surface::extract_all_closed_owned`]: the fast path on a mesh it owns; `Err` gives the
/// mesh back, its triangles in their input order and ids, its positions in double precision.
pub(super) fn extract_owned(
    mesh: CompactMesh,
    direction: [f64; 3],
) -> std::result::Result<Vec<Surface>, Box<Mesh>> {
    let CompactMesh {
        positions,
        triangles,
        polygons,
    } = mesh;
    let store = positions.store().clone();
    let degree = degrees(&store, positions.len(), &triangles);
    let heights = match positions.points() {
        Points::Single(p) => measure(p, &degree, direction),
        Points::Double(p) => measure(p, &degree, direction),
    };
    let (faces, measured) = (Faces::Owned(triangles), Some((degree, heights)));
    let points = positions.points();
    extract_consistent_in(points, faces, measured, &store, direction).map_err(|t| {
        Box::new(Mesh {
            positions: positions.into_double(),
            triangles: t.expect("owned triangles come back"),
            polygons,
        })
    })
}

/// The input triangles as the fast path gets them.
enum Faces<'a> {
    /// The caller's, left as they are: bucketed into an array of their own.
    Borrowed(&'a [[u32; 3]]),
    /// The caller's to spend: mapped to sweep positions in place, then bucketed with their
    /// input positions and freed; rebuilt in their input order and ids when the fast path
    /// fails.
    Owned(Array<[u32; 3]>),
}

/// [`extract_all_consistent`] on positions of either precision, arrays from `store`. On
/// failure, the owned triangles come back as they came in.
fn extract_consistent_in(
    points: Points,
    triangles: Faces,
    measured: Option<(Array<u32>, Heights)>,
    store: &Store,
    direction: [f64; 3],
) -> std::result::Result<Vec<Surface>, Option<Array<[u32; 3]>>> {
    match points {
        Points::Single(p) => extract_consistent_with(p, triangles, measured, store, direction),
        Points::Double(p) => extract_consistent_with(p, triangles, measured, store, direction),
    }
}

/// Whether a face has three distinct vertices (the others are left out).
#[inline]
fn proper(t: &[u32; 3]) -> bool {
    t[0] != t[1] && t[1] != t[2] && t[0] != t[2]
}

/// The number of proper faces at each vertex, in input ids (where a face's vertices are near
/// each other in memory); a vertex of none is left out of the surfaces.
fn degrees(store: &Store, nv: usize, triangles: &[[u32; 3]]) -> Array<u32> {
    let mut degree: Array<u32> = store.zeroed(nv);
    {
        let degree: &mut [u32] = &mut degree;
        for t in triangles.iter().filter(|t| proper(t)) {
            for &v in t {
                degree[v as usize] += 1;
            }
        }
    }
    degree
}

/// The number of vertices with faces and the range of their heights.
#[derive(Debug, Clone, Copy)]
pub(super) struct Heights {
    n: usize,
    lo: f64,
    hi: f64,
    finite: bool,
    /// The largest `|p0 d0| + |p1 d1| + |p2 d2|`, which bounds the heights' roundings.
    mag: f64,
}

impl Heights {
    fn new() -> Heights {
        Heights {
            n: 0,
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            finite: true,
            mag: 0.0,
        }
    }

    #[inline(always)]
    fn add(&mut self, p: [f64; 3], d: [f64; 3]) {
        let h = height_along(p, d);
        self.n += 1;
        (self.lo, self.hi) = (self.lo.min(h), self.hi.max(h));
        self.finite &= h.is_finite();
        let m = (p[0] * d[0]).abs() + (p[1] * d[1]).abs() + (p[2] * d[2]).abs();
        self.mag = self.mag.max(m);
    }
}

/// The [`Heights`] of the vertices with faces (a pass over the positions, which are
/// single precision when the input allows: 12 bytes a vertex to read).
fn measure(points: impl Coords, degree: &[u32], direction: [f64; 3]) -> Heights {
    let mut heights = Heights::new();
    for (p, &g) in points.each().zip(degree) {
        if g > 0 {
            heights.add(p, direction);
        }
    }
    heights
}

/// [`extract_consistent_in`] for one precision of the positions: the sweep order, the faces
/// bucketed, the rings chained and the components found, then the surfaces split and turned
/// outward ([`extract_all_consistent`] tells the why of each step).
fn extract_consistent_with(
    points: impl Coords,
    input: Faces,
    measured: Option<(Array<u32>, Heights)>,
    store: &Store,
    direction: [f64; 3],
) -> std::result::Result<Vec<Surface>, Option<Array<[u32; 3]>>> {
    let store = store.clone();
    let borrowed = match input {
        Faces::Borrowed(t) => Some(t),
        Faces::Owned(_) => None,
    };
    let triangles: &[[u32; 3]] = match &input {
        Faces::Borrowed(t) => t,
        Faces::Owned(t) => t,
    };
    let nv = points.len();
    let (degree, heights) = measured.unwrap_or_else(|| {
        let degree = degrees(&store, nv, triangles);
        let heights = measure(points, &degree, direction);
        (degree, heights)
    });
    let (order, rank, link_start) = sweep_order(points, &degree, heights, &store, direction);
    let mut buckets = bucket_faces(input, rank, heights.n, &store);
    let mapped = buckets.bounds[buckets.nblocks];
    let spent = buckets.spent.take();
    let (link, fill) = match chain_rings(&store, &buckets, &link_start, &order, spent, degree) {
        Ok(rings) => rings,
        Err(fill) => {
            let Buckets {
                faces,
                bounds,
                tags,
                ..
            } = &buckets;
            let back = tags
                .as_ref()
                .map(|tags| restore_input(&store, faces, tags, bounds, &order, mapped));
            drop(fill);
            return Err(back);
        }
    };
    let Buckets {
        faces,
        bounds,
        nblocks,
        tags,
        rank,
        span,
        ..
    } = buckets;
    let first_faces = match (borrowed, &rank, &tags) {
        (Some(triangles), Some(rank), _) => FirstFaces::Input(triangles, rank),
        (_, _, Some(tags)) => FirstFaces::Bucketed(&faces, tags, &bounds, nblocks),
        _ => unreachable!("borrowed triangles keep `rank`, owned ones have their buckets"),
    };
    let (count, comp) = components_in_sweep_order(&store, first_faces, fill);
    drop((rank, tags));
    // Without a triangle list to take their place, the bucketed faces are spent (12 bytes a
    // face less at the extraction's peak, which is the run's on large meshes).
    drop(faces);
    let positions = points.gather(&store, &order);
    let rings = (order, link_start, link);
    Ok(surfaces(
        &store,
        count,
        comp,
        rings,
        positions,
        direction,
        heights.mag,
        span,
    ))
}

/// The surfaces of the `count` components (`comp`: each sweep position's) of the rings
/// `(order, link_start, link)` in sweep positions, in local ids, each turned outward.
#[allow(clippy::too_many_arguments)]
fn surfaces(
    store: &Store,
    count: u32,
    comp: Array<u32>,
    (order, link_start, link): (Array<u32>, Array<u32>, Array<u32>),
    positions: Positions,
    direction: [f64; 3],
    mag: f64,
    span: u32,
) -> Vec<Surface> {
    let parts: Vec<Parts> = if count == 1 {
        drop(comp);
        vec![(order, positions, link_start, link)]
    } else {
        let parts = split_components(store, count, &comp, &order, &positions, &link_start, &link);
        drop(positions);
        parts
    };
    let mut out = Vec::with_capacity(parts.len());
    for (global, positions, link_start, mut link) in parts {
        // One surface: its lowest vertex decides, unless that is too close to call.
        let lowest = (count == 1)
            .then(|| lowest_inward(positions.points(), &link_start, &link, direction, mag))
            .flatten();
        match lowest {
            Some(inward) => {
                debug_assert_eq!(
                    inward,
                    volume(positions.points(), ring_faces(&link_start, &link)) < 0.0,
                    "the lowest vertex and the volume disagree"
                );
                if inward {
                    reverse_rings(&link_start, &mut link);
                }
            }
            None => orient_outward_rings(positions.points(), &link_start, &mut link),
        }
        out.push(Surface {
            global,
            positions,
            triangles: store.with_capacity(0),
            link_start,
            link,
            reoriented_faces: 0,
            seals: None,
            span: Some(span),
        });
    }
    out
}

/// The sweep order of the vertices with faces (`order`: input id of each sweep position),
/// each input vertex's sweep position (`rank`, `u32::MAX` for a vertex of no face), and the
/// CSR offsets of the rings in sweep positions (`link_start`, from the degrees).
fn sweep_order(
    points: impl Coords,
    degree: &[u32],
    heights: Heights,
    store: &Store,
    direction: [f64; 3],
) -> (Array<u32>, Array<u32>, Array<u32>) {
    let Heights {
        n, lo, hi, finite, ..
    } = heights;
    let nv = points.len();
    let height = |p: [f64; 3]| height_along(p, direction);
    let mut order: Array<u32> = store.zeroed(n);
    // Every vertex has a sweep position when every vertex has a face: then every entry is
    // written, and the fill is spared.
    let mut rank: Array<u32> = if n == nv {
        store.zeroed(nv)
    } else {
        store.filled(nv, u32::MAX)
    };
    let mut link_start: Array<u32> = store.zeroed(n + 1);
    {
        let (order, rank, start): (&mut [u32], &mut [u32], &mut [u32]) =
            (&mut order, &mut rank, &mut link_start);
        // The degree rides along in the low half of each record (ids are unique, so it never
        // decides the order), which spares a random read of `degree` per vertex in sweep
        // order.
        let record = |v: usize, h: f64| [height_key(h), (v as u64) << 32 | degree[v] as u64];
        let mut i = 0;
        let mut emit = |sorted: &[[u64; 2]]| {
            for k in sorted {
                order[i] = (k[1] >> 32) as u32;
                rank[(k[1] >> 32) as usize] = i as u32;
                start[i + 1] = start[i] + k[1] as u32;
                i += 1;
            }
        };
        if n as u64 * 16 <= store.run_bytes() && finite && hi > lo && (hi - lo).is_finite() {
            // Bucketed linearly in the height (the float bits crowd most heights into a few
            // exponents), a few thousand records a bucket, straight from the positions; each
            // bucket is then sorted, and read out, while it is in cache.
            let buckets = (n >> 11).next_power_of_two().clamp(1, 1 << 12);
            let scale = buckets as f64 / (hi - lo);
            let bucket = |h: f64| (((h - lo) * scale) as usize).min(buckets - 1);
            let mut bounds = vec![0usize; buckets + 1];
            for (p, &g) in points.each().zip(degree.iter()) {
                if g > 0 {
                    bounds[bucket(height(p)) + 1] += 1;
                }
            }
            for b in 0..buckets {
                bounds[b + 1] += bounds[b];
            }
            let mut next = bounds.clone();
            let mut keys: Array<[u64; 2]> = store.zeroed(n);
            for (v, (p, &g)) in points.each().zip(degree.iter()).enumerate() {
                if g > 0 {
                    let h = height(p);
                    let at = &mut next[bucket(h)];
                    keys[*at] = record(v, h);
                    *at += 1;
                }
            }
            let largest = bounds.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0);
            // Skewed heights leave a large bucket, whose scratch space is an array.
            let mut scratch: Array<[u64; 2]> = if largest <= 1 << 16 {
                store.from_vec(vec![[0u64; 2]; largest])
            } else {
                store.zeroed(largest)
            };
            for w in bounds.windows(2) {
                let run = &mut keys[w[0]..w[1]];
                sort::sort_pairs_in(run, &mut scratch[..w[1] - w[0]]);
                emit(run);
            }
        } else {
            // Sized first: grown by doubling, the array would be copied and faulted in twice
            // over.
            let mut keys: Array<[u64; 2]> = store.zeroed(n);
            for (k, v) in keys.iter_mut().zip((0..nv).filter(|&v| degree[v] > 0)) {
                *k = record(v, height(points.at(v)));
            }
            // Sorted as pairs, so that ties of height break by id.
            let keys = if n as u64 * 16 <= store.run_bytes() {
                sort::sort_pairs(keys)
            } else {
                sort::sort_records(keys, store.run_bytes())
            };
            emit(&keys);
        }
    }
    (order, rank, link_start)
}

/// The faces in sweep positions, bucketed by the block of their lowest vertex, and what the
/// chaining and the components need of them.
struct Buckets {
    /// The bucketed faces: the proper ones (the first `bounds[nblocks]`) in sweep positions,
    /// then, for owned input, the degenerate ones in input ids.
    faces: Array<[u32; 3]>,
    /// Where each bucket starts (one more for the degenerate faces' bucket, and the end).
    bounds: Vec<usize>,
    /// The highest vertex of a face in each bucket.
    reach: Vec<u32>,
    /// The largest spread of a face's sweep positions (a bound on the edge span).
    span: u32,
    /// Blocks are of `1 << shift` vertices.
    shift: u32,
    /// The number of blocks.
    nblocks: usize,
    /// Owned input: the bucket of each input face, in input order.
    tags: Option<Array<u16>>,
    /// Owned input: the spent input triangles, whose memory takes the rings.
    spent: Option<Array<[u32; 3]>>,
    /// Borrowed input: the sweep position of each input vertex (owned input drops it).
    rank: Option<Array<u32>>,
}

/// Buckets the faces of `input` ([`Buckets`]) by `rank`, the sweep positions of the `n`
/// vertices with faces.
fn bucket_faces(input: Faces, rank: Array<u32>, n: usize, store: &Store) -> Buckets {
    // Faces in sweep positions, bucketed by the block of their lowest vertex. Owned
    // triangles are mapped in place by the pass that counts the buckets (so that the scatter
    // reads no `rank` again), which also notes each face's bucket in input order (2 bytes);
    // they are then scattered, stably, and spent (their memory takes the rings): from there
    // on the extraction holds 14 bytes a face of them instead of 24 (the input triangles and
    // the bucketed faces). Replaying the buckets in input order finds each input face among
    // the bucketed ones: the input comes back from the two on failure, and each component's
    // first face. Degenerate faces (left in input ids) go to a last bucket of their own.
    // Blocks of 2^14 vertices, larger past 2^29 vertices so that a bucket fits 2 bytes.
    let shift = 14u32.max((u32::BITS - (n as u32).leading_zeros()).saturating_sub(15));
    let nblocks = (n >> shift) + 1;
    debug_assert!(nblocks < u16::MAX as usize);
    let block = |s: &[u32; 3]| (s[0].min(s[1]).min(s[2]) >> shift) as usize;
    let mut bounds = vec![0usize; nblocks + 2];
    // The highest vertex of a face in each bucket: how far up its pairs reach.
    let mut reach = vec![0u32; nblocks];
    let mut span = 0u32;
    let (faces, owned, rank) = {
        let r: &[u32] = &rank;
        let swept = |t: &[u32; 3]| t.map(|v| r[v as usize]);
        // Every two corners of a face are an edge, so the largest spread of a face's
        // positions is the largest of an edge's: the sweep's [`Surface::edge_span`], here
        // for two operations a face instead of the sweep's pass over the rings (0.12 s on
        // 21.87M triangles).
        let count = |bounds: &mut [usize], reach: &mut [u32], span: &mut u32, s: &[u32; 3]| {
            let b = block(s);
            bounds[b + 1] += 1;
            let top = s[0].max(s[1]).max(s[2]);
            reach[b] = reach[b].max(top);
            *span = (*span).max(top - s[0].min(s[1]).min(s[2]));
        };
        match input {
            Faces::Borrowed(t) => {
                for t in t.iter().filter(|t| proper(t)) {
                    count(&mut bounds, &mut reach, &mut span, &swept(t));
                }
                for b in 0..=nblocks {
                    bounds[b + 1] += bounds[b];
                }
                let mut next = bounds.clone();
                let mut faces: Array<[u32; 3]> = store.zeroed(bounds[nblocks]);
                let out: &mut [[u32; 3]] = &mut faces;
                for s in t.iter().filter(|t| proper(t)).map(swept) {
                    let at = &mut next[block(&s)];
                    out[*at] = s;
                    *at += 1;
                }
                (faces, None, Some(rank))
            }
            Faces::Owned(mut t) => {
                let mut tags: Array<u16> = store.zeroed(t.len());
                for (x, tag) in t.iter_mut().zip(tags.iter_mut()) {
                    if proper(x) {
                        *x = swept(x);
                        count(&mut bounds, &mut reach, &mut span, x);
                        *tag = block(x) as u16;
                    } else {
                        bounds[nblocks + 1] += 1;
                        *tag = nblocks as u16;
                    }
                }
                // Only the borrowed input's components need it further on.
                drop(rank);
                for b in 0..=nblocks {
                    bounds[b + 1] += bounds[b];
                }
                let mut next = bounds.clone();
                let mut faces: Array<[u32; 3]> = store.zeroed(t.len());
                let out: &mut [[u32; 3]] = &mut faces;
                for (s, &tag) in t.iter().zip(tags.iter()) {
                    let at = &mut next[tag as usize];
                    out[*at] = *s;
                    *at += 1;
                }
                (faces, Some((tags, t)), None)
            }
        }
    };
    // The spent input triangles' memory takes the rings (as large: 3 ids a face), which
    // spares faulting in a fresh array.
    let (tags, spent) = match owned {
        Some((tags, t)) => (Some(tags), Some(t)),
        None => (None, None),
    };
    Buckets {
        faces,
        bounds,
        reach,
        span,
        shift,
        nblocks,
        tags,
        spent,
        rank,
    }
}

/// The rings in sweep positions, chained from the successor pairs of the bucketed faces, and
/// the degrees' array turned into the union-find of the components ([`join_lower`]);
/// `Err` (with that array) when some vertex's pairs are not one cycle.
fn chain_rings(
    store: &Store,
    buckets: &Buckets,
    link_start: &Array<u32>,
    order: &[u32],
    spent: Option<Array<[u32; 3]>>,
    degree: Array<u32>,
) -> std::result::Result<(Array<u32>, Array<u32>), Array<u32>> {
    let Buckets {
        faces,
        bounds,
        reach,
        shift,
        nblocks,
        ..
    } = buckets;
    let (shift, nblocks) = (*shift, *nblocks);
    let n = link_start.len() - 1;
    // (from, to) successor pairs per vertex, from << 32 | to: face (a, b, c) says that
    // around a, b is followed by c. Then chained into rings, block by block: once the faces
    // of buckets 0..=b are in, every vertex of block b has all its pairs (its faces' lowest
    // vertices are not above it). So the pairs only need to be held from the lowest vertex
    // not yet chained up to the highest vertex reached so far: a window of the half-edges,
    // kept in a ring buffer that stays in cache, instead of 8 bytes per half-edge written to
    // fresh memory and read back.
    let start: &[u32] = link_start;
    let half_edges = start[n] as usize;
    let mut window = 0usize;
    let mut top = 0u32;
    for (b, &r) in reach.iter().enumerate() {
        top = top.max(r);
        let first = (b << shift).min(n);
        window = window.max((start[(top as usize + 1).min(n)] - start[first]) as usize);
    }
    let cap = window.next_power_of_two();
    // Where the window is no smaller than the array (a mesh with faces that span most of the
    // sweep), the pairs are indexed directly.
    let (cap, mask) = if cap < half_edges {
        (cap, cap - 1)
    } else {
        (half_edges, usize::MAX)
    };
    let mut pairs: Array<u64> = store.zeroed(cap);
    // Every ring is written before it is read (a failed one is not read at all).
    let mut link: Array<u32> = match spent {
        Some(t) => t.recast(half_edges),
        None => store.zeroed(half_edges),
    };
    // The degrees are spent: their array holds the fill positions.
    let mut fill = degree;
    fill.truncate(n);
    fill.copy_from_slice(&start[..n]);
    let chained = 'rings: {
        let pairs: &mut [u64] = &mut pairs;
        let fill: &mut [u32] = &mut fill;
        let (ring_out, order): (&mut [u32], &[u32]) = (&mut link, order);
        let mut wrapped: Vec<u64> = Vec::new();
        for b in 0..nblocks {
            for s in &faces[bounds[b]..bounds[b + 1]] {
                for k in 0..3 {
                    let v = s[k] as usize;
                    pairs[fill[v] as usize & mask] =
                        (s[(k + 1) % 3] as u64) << 32 | s[(k + 2) % 3] as u64;
                    fill[v] += 1;
                }
            }
            for v in (b << shift).min(n)..((b + 1) << shift).min(n) {
                let range = start[v] as usize..start[v + 1] as usize;
                let lo = range.start & mask;
                let group = if lo + range.len() <= cap {
                    &mut pairs[lo..lo + range.len()]
                } else {
                    wrapped.clear();
                    wrapped.extend_from_slice(&pairs[lo..]);
                    wrapped.extend_from_slice(&pairs[..range.len() - (cap - lo)]);
                    &mut wrapped[..]
                };
                if chain(group, order, &mut ring_out[range.clone()]).is_none() {
                    break 'rings false;
                }
                // Its pairs are all in, so v's fill position is spent: the slot holds its
                // parent in the union-find of the components from now on.
                join_lower(fill, v, &ring_out[range]);
            }
        }
        true
    };
    drop(pairs);
    if !chained {
        drop(link);
        return Err(fill);
    }
    Ok((link, fill))
}

/// The input triangles back from the bucketed faces: the first `mapped` (the proper ones)
/// back in input ids (`order`), in input order: the buckets (`tags`, starting at `bounds`)
/// replayed as the stable scatter filled them.
fn restore_input(
    store: &Store,
    faces: &[[u32; 3]],
    tags: &[u16],
    bounds: &[usize],
    order: &[u32],
    mapped: usize,
) -> Array<[u32; 3]> {
    let mut next = bounds.to_vec();
    store.from_fn(tags.len(), |i| {
        let b = tags[i] as usize;
        let k = next[b];
        next[b] += 1;
        if k < mapped {
            faces[k].map(|s| order[s as usize])
        } else {
            faces[k]
        }
    })
}

/// One component's input ids, positions, ring offsets and rings.
type Parts = (Array<VertexId>, Positions, Array<u32>, Array<u32>);

/// Splits arrays in the sweep positions of all vertices into each component's, in local ids
/// (the position among the component's vertices): every array is read front to back and each
/// component's is written front to back.
fn split_components(
    store: &Store,
    count: u32,
    comp: &[u32],
    order: &[u32],
    positions: &Positions,
    link_start: &[u32],
    link: &[u32],
) -> Vec<Parts> {
    let ncomp = count as usize;
    let mut local: Array<u32> = store.zeroed(order.len());
    let (mut sizes, mut half_edges) = (vec![0usize; ncomp], vec![0usize; ncomp]);
    for i in 0..order.len() {
        let c = comp[i] as usize;
        local[i] = sizes[c] as u32;
        sizes[c] += 1;
        half_edges[c] += (link_start[i + 1] - link_start[i]) as usize;
    }
    let mut parts: Vec<(Array<VertexId>, Array<u32>, Array<u32>)> = (0..ncomp)
        .map(|c| {
            let mut start: Array<u32> = store.with_capacity(sizes[c] + 1);
            start.push(0);
            (
                store.with_capacity(sizes[c]),
                start,
                store.with_capacity(half_edges[c]),
            )
        })
        .collect();
    let local: &[u32] = &local;
    for i in 0..order.len() {
        let (global, start, ring) = &mut parts[comp[i] as usize];
        global.push(order[i]);
        for &w in &link[link_start[i] as usize..link_start[i + 1] as usize] {
            ring.push(local[w as usize]);
        }
        start.push(ring.len() as u32);
    }
    // Each component's positions in the precision of the whole.
    fn split<T: bytemuck::Pod>(
        store: &Store,
        sizes: &[usize],
        comp: &[u32],
        rows: &[T],
    ) -> Vec<Array<T>> {
        let mut out: Vec<Array<T>> = sizes.iter().map(|&n| store.with_capacity(n)).collect();
        for (&c, &r) in comp.iter().zip(rows) {
            out[c as usize].push(r);
        }
        out
    }
    let positions: Vec<Positions> = match positions {
        Positions::Single(p) => split(store, &sizes, comp, p)
            .into_iter()
            .map(Positions::Single)
            .collect(),
        Positions::Double(p) => split(store, &sizes, comp, p)
            .into_iter()
            .map(Positions::Double)
            .collect(),
    };
    parts
        .into_iter()
        .zip(positions)
        .map(|((global, start, ring), pos)| (global, pos, start, ring))
        .collect()
}
