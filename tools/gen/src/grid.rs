//! Thickened grid graphs: the plate with square holes and the lattice of beams.
//!
//! One voxel construction serves both. Grid nodes sit at `i * s` voxels along
//! each axis (`s` = spacing), and a voxel coordinate `x` is *on grid* when
//! `x mod s < t` (`t` = beam thickness, `s - t >= 2`). A voxel is solid when at
//! least two of its three coordinates are on grid: nodes (three on grid) are
//! `t^3` cubes, and beams (two on grid) join neighbouring nodes with a `t x t`
//! cross section. The extent is `a*s + t` voxels along x (likewise `b`, `c`),
//! so the last node is complete. For `c = 0` (a single layer) z spans
//! `[0, d)` and every z layer counts as on grid: the plate is the lattice's
//! `c = 0` case with depth `d = t` and gets `a x b` square holes of `(s-t)^2`
//! voxels; the voxel plate ([`crate::voxplate`]) is the same with any depth
//! `d >= 1`.
//!
//! The surface is the set of voxel faces between a solid and an empty voxel,
//! each split into two triangles, oriented outward, with vertices at the
//! shared lattice points. Positions are divided by a unit of `u` voxels:
//! `u = s` for [`plate`] and [`lattice`], so nodes are 1 unit apart, and
//! `u = 1` for the voxel plate, so mesh units are voxels.
//!
//! # Why the surface is a closed 2-manifold
//!
//! In the interior of the extent, solidity is `maj(gx(x), gy(y), gz(z))` of
//! three per-axis bits. Fixing one bit turns it into `OR` (bit 1) or `AND`
//! (bit 0) of the other two, and a 2x2 block of `f(x, y) = gx(x) op gy(y)`
//! with `op` in {OR, AND} is never a diagonal (a diagonal would need both
//! `op(p, q) = op(p', q') != op(p, q') = op(p', q)`, impossible for monotone
//! `op`). So no edge is shared by two diagonally opposite solid voxels only.
//! At a lattice point, the eight voxels around it form a 2x2x2 block whose
//! boundary is a single disk iff there is no diagonal around any of the six
//! edges from the point (none, as just shown) and both the solid and the
//! empty voxels of the block are face-connected. If one axis' two bits are
//! equal the block is a prism over an OR/AND square, whose solid part (a
//! union of rows and columns, or a sub-rectangle) and empty part are
//! connected. Otherwise, up to reflection, solid = `{011, 101, 110, 111}`,
//! connected through `111`, and empty = `{000, 100, 010, 001}`, connected
//! through `000`. Outside the extent every voxel is empty; the first and last
//! voxel layers along each axis are on grid in that axis (`0 mod s < t` and
//! `(a*s + t - 1) mod s = t - 1 < t`; along z for `c = 0`, every layer), so
//! the in-range part of a block at the border is an OR pattern (or smaller),
//! which is connected, and the empty part is connected through the
//! out-of-range layer. Hence every edge lies on exactly two faces and every
//! vertex link is one cycle; the tests check it.
//!
//! # Counts and genus
//!
//! With `V`, `E` the node and beam counts of the grid graph, the solid is a
//! union of `V` node cubes and `E` beams meeting face to face, so the surface
//! has exactly `Q = 4 E t (s - t) + (6V - 2E) t^2` quads, `2Q` triangles,
//! `Q + 2 - 2g` vertices, and genus `g = E - V + 1` (the solid is a
//! thickened connected graph, a handlebody). A single layer of depth `d` has
//! the footprint's area `V t^2 + E t (s - t)` twice (top and bottom) plus `d`
//! times its perimeter `2E (s - t) + (4V - 2E) t`, which for `d = t` is the
//! same `Q`.
//!
//! # Core curves
//!
//! The spanning tree `T` of the grid graph holds every z-edge, the y-edges in
//! the plane `z = 0` and the x-edges on the line `y = z = 0`. For the k-th
//! non-tree edge (x-edges off that line, then y-edges off that plane),
//! `interior[k]` is its fundamental cycle through the node centres (beam
//! centerlines, `t/2` voxels from every face, `d/2` from the top and bottom of
//! a single layer), and `exterior[k]` a square (a rectangle for `d != t`)
//! around the midpoint of that beam, in the plane perpendicular to it, whose
//! half-size along each axis is half the beam's extent plus `(s - t)/2`
//! voxels (`s/2` for `d = t`). That plane cuts only beams parallel to the
//! edge, each a `t x t` (or `t x d`) rectangle; the loop passes `(s - t)/2 >= 1`
//! voxel from its own beam and from its neighbours, so it is outside the solid
//! and bounds a disk crossed by that beam alone. Fundamental cycle `i` uses
//! non-tree edge `j` iff `i = j`, hence `Lk(interior[i], exterior[j]) = δ_ij`
//! (squares are oriented for +1).
//!
//! # Performance
//!
//! Generation streams over z layers keeping two planes of vertex ids
//! (`(nx+1)(ny+1)` `u32` each) and hands vertices and triangles to a sink
//! in output order: memory is the output plus two planes for [`lattice`],
//! and the two planes alone for the streamed writer
//! ([`crate::GridStream`]), which runs the mesher once per pass.
//! Within a layer each row `y` is one of three kinds (empty, beams only, full),
//! so x-faces come from precomputed per-kind transition lists, and faces
//! between two rows or two layers are only scanned where the row kinds differ:
//! the work is proportional to the output, not to the voxel count.

use crate::{ParamError, Shape};
use std::io;

type V3 = [f64; 3];

/// Parameters of [`plate`] and [`lattice`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GridParams {
    /// Number of cells along x.
    pub a: u32,
    /// Number of cells along y.
    pub b: u32,
    /// Number of cells along z (0 gives a plate; ignored by [`plate`]).
    pub c: u32,
    /// Node spacing `s`, in voxels.
    pub spacing: u32,
    /// Beam thickness `t`, in voxels; `spacing - thickness >= 2`.
    pub thickness: u32,
}

impl Default for GridParams {
    /// The default lattice, `2 x 2 x 2` cells (genus 28).
    fn default() -> Self {
        GridParams::lattice(2, 2, 2)
    }
}

/// Upper bound on the lattice points of one z plane: the generator keeps two
/// planes of `u32` vertex ids, 2 x 256 MiB at this bound.
pub(crate) const MAX_PLANE_POINTS: u64 = 1 << 26;

impl GridParams {
    /// Default node spacing in voxels.
    pub const DEFAULT_SPACING: u32 = 4;
    /// Default beam thickness in voxels.
    pub const DEFAULT_THICKNESS: u32 = 2;

    /// A plate with `a x b` holes and the default spacing and thickness.
    pub fn plate(a: u32, b: u32) -> Self {
        GridParams::lattice(a, b, 0)
    }

    /// An `a x b x c` lattice with the default spacing and thickness.
    pub fn lattice(a: u32, b: u32, c: u32) -> Self {
        GridParams {
            a,
            b,
            c,
            spacing: Self::DEFAULT_SPACING,
            thickness: Self::DEFAULT_THICKNESS,
        }
    }

    /// Default parameters for [`plate`]: 3 x 1 holes (a chain, genus 3).
    pub fn plate_default() -> Self {
        GridParams::plate(3, 1)
    }

    /// Node and beam counts of the grid graph, in `u128` so that no `u32`
    /// dimensions can overflow them.
    fn graph_counts(&self) -> (u128, u128) {
        let (a, b, c) = (self.a as u128, self.b as u128, self.c as u128);
        let v = (a + 1) * (b + 1) * (c + 1);
        let e = a * (b + 1) * (c + 1) + (a + 1) * b * (c + 1) + (a + 1) * (b + 1) * c;
        (v, e)
    }

    fn genus_wide(&self) -> u128 {
        let (v, e) = self.graph_counts();
        e + 1 - v
    }

    /// Quad count (saturating: only extreme, invalid parameters reach it).
    fn quads(&self) -> u128 {
        let (v, e) = self.graph_counts();
        let (s, t) = (self.spacing as u128, self.thickness as u128);
        let beams = (4 * e)
            .saturating_mul(t)
            .saturating_mul(s.saturating_sub(t));
        // Node faces not covered by a beam; 6V >= 2E as degrees are <= 6.
        let ends = (6 * v - 2 * e).saturating_mul(t).saturating_mul(t);
        beams.saturating_add(ends)
    }

    fn vertices_wide(&self) -> u128 {
        self.quads()
            .saturating_add(2)
            .saturating_sub(2 * self.genus_wide())
    }

    /// Genus `E - V + 1` of the grid graph, which is the genus of the
    /// surface of [`lattice`] with these parameters (saturates at
    /// `u64::MAX`).
    pub fn genus(&self) -> u64 {
        self.genus_wide().try_into().unwrap_or(u64::MAX)
    }

    /// Exact number of triangles of [`lattice`] with these parameters
    /// (saturates at `u64::MAX`).
    pub fn triangle_count(&self) -> u64 {
        self.quads()
            .saturating_mul(2)
            .try_into()
            .unwrap_or(u64::MAX)
    }

    /// Exact number of vertices of [`lattice`] with these parameters
    /// (`Q + 2 - 2g` from the Euler characteristic of the quad mesh;
    /// saturates at `u64::MAX`).
    pub fn vertex_count(&self) -> u64 {
        self.vertices_wide().try_into().unwrap_or(u64::MAX)
    }

    /// Checks the parameters; [`plate`] and [`lattice`] panic with this error
    /// otherwise.
    pub fn validate(&self) -> Result<(), ParamError> {
        let (s, t) = (self.spacing, self.thickness);
        if t < 1 {
            return Err(ParamError(
                "grid: thickness must be at least 1 voxel".into(),
            ));
        }
        // Holes of at least 2 voxels leave the exterior cores (half-size s/2)
        // at least one voxel clear of every beam.
        if s < t.saturating_add(2) {
            return Err(ParamError(format!(
                "grid: spacing must exceed thickness by at least 2 voxels, got spacing {s} thickness {t}"
            )));
        }
        let extent = |n: u32| n as u128 * s as u128 + t as u128;
        let plane = (extent(self.a) + 1) * (extent(self.b) + 1);
        if plane > MAX_PLANE_POINTS as u128 {
            return Err(ParamError(format!(
                "grid: a z plane has {plane} lattice points, more than {MAX_PLANE_POINTS}; reduce a, b or the spacing"
            )));
        }
        if extent(self.c) > u32::MAX as u128 {
            return Err(ParamError("grid: extent along z too large".into()));
        }
        let verts = self.vertices_wide();
        if verts > i32::MAX as u128 {
            return Err(ParamError(format!(
                "grid: {verts} vertices exceed the PLY int index range"
            )));
        }
        Ok(())
    }
}

/// A plate with `p.a x p.b` square holes, genus `a*b`, one beam thick
/// (`p.c` is ignored). With `b = 1` it is a chain of `a` holes.
///
/// # Panics
/// If [`GridParams::validate`] fails.
pub fn plate(p: &GridParams) -> Shape {
    grid_shape("plate", &GridParams { c: 0, ..*p })
}

/// Validates `p` (panicking on failure) and meshes it with nodes 1 unit apart.
fn grid_shape(name: &str, p: &GridParams) -> Shape {
    if let Err(e) = p.validate() {
        panic!("{e}");
    }
    mesh(name, &Voxels::of_grid(p))
}

/// An `a x b x c` lattice of square beams, genus `E - V + 1` of the grid
/// graph (4 x 4 x 4: 176; 3 x 3 x 3: 81; 2 x 2 x 2: 28).
///
/// # Panics
/// If [`GridParams::validate`] fails.
pub fn lattice(p: &GridParams) -> Shape {
    grid_shape("lattice", p)
}

/// Vertex ids of one lattice plane, stored as id + 1. A slot holds a vertex
/// of this plane iff it exceeds `mark`, the number of ids allocated when the
/// plane was started: smaller values are left over from an earlier plane, so
/// reusing the buffer for the next plane needs no clearing (clearing it took
/// a fifth of the mesher's time).
struct Plane {
    slots: Vec<u32>,
    mark: u32,
}

/// A lattice point `(x, y, z)`, in voxels (validated extents fit `u32`).
pub(crate) type Point = [u32; 3];

/// Position of lattice point `pt` in mesh units (`inv` = 1 / unit), exactly
/// as [`mesh`] stores it.
#[inline]
pub(crate) fn position(pt: Point, inv: f64) -> V3 {
    [pt[0] as f64 * inv, pt[1] as f64 * inv, pt[2] as f64 * inv]
}

/// The two triangles of a quad `q0 q1 q2 q3` (counterclockwise seen from
/// outside if `outward`, else clockwise), as corner indices: they share the
/// diagonal `q0 q2` and are oriented outward.
#[inline]
pub(crate) fn quad_triangles(outward: bool) -> [[usize; 3]; 2] {
    if outward {
        [[0, 1, 2], [0, 2, 3]]
    } else {
        [[0, 3, 2], [0, 2, 1]]
    }
}

/// Receives the mesh from [`mesh_into`] as it is generated, in output order.
pub(crate) trait Sink {
    /// A new vertex at lattice point `pt`; ids are allocated in call order,
    /// from 0.
    fn vertex(&mut self, pt: Point) -> io::Result<()>;
    /// A quad by corner ids, with the corners' lattice points: its triangles
    /// are [`quad_triangles`]`(outward)`, in that order.
    fn quad(&mut self, ids: [u32; 4], pts: [Point; 4], outward: bool) -> io::Result<()>;
}

/// Vertex ids are allocated on first use and handed to the sink with the faces.
struct Mesher<'a, S> {
    sink: &'a mut S,
    next: u32,
    stride: usize,
}

impl<S: Sink> Mesher<'_, S> {
    /// Id of lattice point `(x, y, z)`, whose plane of ids is `plane`, with
    /// the point.
    #[inline]
    fn vid(&mut self, plane: &mut Plane, x: usize, y: usize, z: usize) -> io::Result<(u32, Point)> {
        let slot = &mut plane.slots[y * self.stride + x];
        let pt = [x as u32, y as u32, z as u32];
        if *slot <= plane.mark {
            // Ids stay below i32::MAX (validated), so id + 1 fits.
            self.next += 1;
            *slot = self.next;
            self.sink.vertex(pt)?;
        }
        Ok((*slot - 1, pt))
    }

    /// Emits quad `q` (counterclockwise seen from outside) if `outward`,
    /// otherwise its reverse.
    #[inline]
    fn quad(&mut self, q: [(u32, Point); 4], outward: bool) -> io::Result<()> {
        // Spelt out: `array::map` was not inlined in this hot path.
        let ids = [q[0].0, q[1].0, q[2].0, q[3].0];
        self.sink
            .quad(ids, [q[0].1, q[1].1, q[2].1, q[3].1], outward)
    }
}

/// Collects the mesh in memory, for [`mesh`].
struct Collect {
    positions: Vec<V3>,
    faces: Vec<[u32; 3]>,
    inv: f64,
}

impl Sink for Collect {
    #[inline]
    fn vertex(&mut self, pt: Point) -> io::Result<()> {
        self.positions.push(position(pt, self.inv));
        Ok(())
    }
    #[inline]
    fn quad(&mut self, ids: [u32; 4], _: [Point; 4], outward: bool) -> io::Result<()> {
        for t in quad_triangles(outward) {
            self.faces.push([ids[t[0]], ids[t[1]], ids[t[2]]]);
        }
        Ok(())
    }
}

/// The voxel set meshed by [`mesh`]: a grid, the depth of a single layer, and
/// the output unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Voxels {
    /// The grid; the caller has validated the whole voxel set.
    pub(crate) grid: GridParams,
    /// Extent along z, in voxels, when `grid.c == 0` (every layer is then on
    /// grid); ignored otherwise.
    pub(crate) depth: u32,
    /// Voxels per mesh unit: positions and cores are divided by it.
    pub(crate) unit: u32,
}

impl Voxels {
    /// The voxels of [`plate`] and [`lattice`]: depth `t`, unit `s`.
    pub(crate) fn of_grid(p: &GridParams) -> Self {
        Voxels {
            grid: *p,
            depth: p.thickness,
            unit: p.spacing,
        }
    }

    /// Extent of a node along z, in voxels: `t`, or the depth of a single layer.
    fn node_depth(&self) -> u32 {
        if self.grid.c == 0 {
            self.depth
        } else {
            self.grid.thickness
        }
    }

    /// Quad count (saturating); equal to [`GridParams::quads`] at depth `t`.
    pub(crate) fn quads(&self) -> u128 {
        let g = &self.grid;
        if g.c > 0 || self.depth == g.thickness {
            return g.quads();
        }
        let (v, e) = g.graph_counts();
        let (s, t, d) = (g.spacing as u128, g.thickness as u128, self.depth as u128);
        let h = s.saturating_sub(t);
        // Footprint area and perimeter; 4V >= 2E as planar degrees are <= 4.
        let area = (v * t * t).saturating_add((e * t).saturating_mul(h));
        let perimeter = (2 * e)
            .saturating_mul(h)
            .saturating_add((4 * v).saturating_sub(2 * e).saturating_mul(t));
        area.saturating_mul(2)
            .saturating_add(perimeter.saturating_mul(d))
    }

    /// Vertex count `Q + 2 - 2g` (saturating).
    pub(crate) fn vertices(&self) -> u128 {
        self.quads()
            .saturating_add(2)
            .saturating_sub(2 * self.grid.genus_wide())
    }
}

/// Meshes the boundary of `v` (see the module documentation); the caller has
/// validated `v`.
pub(crate) fn mesh(name: &str, v: &Voxels) -> Shape {
    let p = &v.grid;
    let mut c = Collect {
        positions: Vec::with_capacity(v.vertices() as usize),
        faces: Vec::with_capacity(2 * v.quads() as usize),
        inv: 1.0 / v.unit as f64,
    };
    mesh_into(v, &mut c).expect("collecting in memory cannot fail");
    debug_assert_eq!(c.faces.len() as u128, 2 * v.quads());
    debug_assert_eq!(c.positions.len() as u128, v.vertices());

    let (interior, exterior) = cores(v);
    Shape {
        name: name.into(),
        positions: c.positions,
        faces: c.faces,
        genus: p.genus() as u32,
        interior,
        exterior,
        optimal: None,
    }
}

/// Generates the boundary of `v` into `sink`: the vertices and triangles of
/// [`mesh`], in the same order, with the same ids. Deterministic, so two runs
/// give the same sequence; stops at the sink's first error.
pub(crate) fn mesh_into<S: Sink>(v: &Voxels, sink: &mut S) -> io::Result<()> {
    let p = &v.grid;
    let (s, t) = (p.spacing as usize, p.thickness as usize);
    let (nx, ny) = (p.a as usize * s + t, p.b as usize * s + t);
    let on_grid = |n: usize| -> Vec<bool> { (0..n).map(|i| i % s < t).collect() };
    let (gx, gy) = (on_grid(nx), on_grid(ny));
    // A single layer is on grid throughout its depth.
    let (nz, gz) = if p.c == 0 {
        (v.depth as usize, vec![true; v.depth as usize])
    } else {
        let nz = p.c as usize * s + t;
        (nz, on_grid(nz))
    };

    // A row (fixed y, z) has kind gy + gz, its number of on-grid bits:
    // 0 empty, 1 solid where x is on grid (nodes and y- or z-beams cut
    // across), 2 solid over the whole extent (along an x-beam).
    let kind = |y: usize, z: usize| gy[y] as u8 + gz[z] as u8;
    let solid = |k: u8, x: usize| match k {
        0 => false,
        1 => gx[x],
        _ => true,
    };
    // x-faces of a row: positions X where solidity changes, with whether the
    // solid side is x < X (outward normal +x).
    let transitions = |k: u8| -> Vec<(usize, bool)> {
        (0..=nx)
            .filter_map(|xx| {
                let left = xx > 0 && solid(k, xx - 1);
                let right = xx < nx && solid(k, xx);
                (left != right).then_some((xx, left))
            })
            .collect()
    };
    let trans = [transitions(0), transitions(1), transitions(2)];

    let stride = nx + 1;
    let mut m = Mesher {
        sink,
        next: 0,
        stride,
    };
    // Vertex ids of lattice planes z (lo) and z + 1 (hi).
    let plane = || Plane {
        slots: vec![0; stride * (ny + 1)],
        mark: 0,
    };
    let (mut lo, mut hi) = (plane(), plane());

    for z in 0..=nz {
        // Faces perpendicular to z at plane z, between voxel layers z-1, z.
        for y in 0..ny {
            let below = if z > 0 { kind(y, z - 1) } else { 0 };
            let above = if z < nz { kind(y, z) } else { 0 };
            if below == above {
                continue;
            }
            for x in 0..nx {
                let sb = solid(below, x);
                if sb == solid(above, x) {
                    continue;
                }
                let q = [
                    m.vid(&mut lo, x, y, z)?,
                    m.vid(&mut lo, x + 1, y, z)?,
                    m.vid(&mut lo, x + 1, y + 1, z)?,
                    m.vid(&mut lo, x, y + 1, z)?,
                ];
                m.quad(q, sb)?;
            }
        }
        if z == nz {
            break;
        }
        // Faces perpendicular to x in voxel layer z.
        for y in 0..ny {
            for &(xx, left) in &trans[kind(y, z) as usize] {
                let q = [
                    m.vid(&mut lo, xx, y, z)?,
                    m.vid(&mut lo, xx, y + 1, z)?,
                    m.vid(&mut hi, xx, y + 1, z + 1)?,
                    m.vid(&mut hi, xx, y, z + 1)?,
                ];
                m.quad(q, left)?;
            }
        }
        // Faces perpendicular to y in voxel layer z, between rows yy-1, yy.
        for yy in 0..=ny {
            let below = if yy > 0 { kind(yy - 1, z) } else { 0 };
            let above = if yy < ny { kind(yy, z) } else { 0 };
            if below == above {
                continue;
            }
            for x in 0..nx {
                let sb = solid(below, x);
                if sb == solid(above, x) {
                    continue;
                }
                let q = [
                    m.vid(&mut lo, x, yy, z)?,
                    m.vid(&mut hi, x, yy, z + 1)?,
                    m.vid(&mut hi, x + 1, yy, z + 1)?,
                    m.vid(&mut lo, x + 1, yy, z)?,
                ];
                m.quad(q, sb)?;
            }
        }
        std::mem::swap(&mut lo, &mut hi);
        hi.mark = m.next;
    }
    Ok(())
}

/// A grid node `(i, j, k)`.
type Node = [u32; 3];

/// Parent of a node in the spanning tree: down z, then down y in the plane
/// `z = 0`, then down x on the line `y = z = 0`.
fn parent(n: Node) -> Option<Node> {
    let [i, j, k] = n;
    if k > 0 {
        Some([i, j, k - 1])
    } else if j > 0 {
        Some([i, j - 1, 0])
    } else if i > 0 {
        Some([i - 1, 0, 0])
    } else {
        None
    }
}

fn path_to_root(mut n: Node) -> Vec<Node> {
    let mut path = vec![n];
    while let Some(q) = parent(n) {
        path.push(q);
        n = q;
    }
    path
}

/// Interior and exterior cores, one pair per non-tree edge.
pub(crate) fn cores(v: &Voxels) -> (Vec<Vec<V3>>, Vec<Vec<V3>>) {
    let p = &v.grid;
    let (s, t, unit) = (p.spacing as f64, p.thickness as f64, v.unit as f64);
    // Extent of a node (and of the beams through it) along each axis.
    let extent = [t, t, v.node_depth() as f64];
    let center = |n: Node| -> V3 {
        let f = |axis: usize| (n[axis] as f64 * s + extent[axis] / 2.0) / unit;
        [f(0), f(1), f(2)]
    };
    // Non-tree edges as (start node, axis): x-edges off the line y = z = 0,
    // then y-edges off the plane z = 0.
    let mut edges = Vec::with_capacity(p.genus() as usize);
    for k in 0..=p.c {
        for j in 0..=p.b {
            if (j, k) != (0, 0) {
                edges.extend((0..p.a).map(|i| ([i, j, k], 0usize)));
            }
        }
    }
    for k in 1..=p.c {
        for j in 0..p.b {
            edges.extend((0..=p.a).map(|i| ([i, j, k], 1usize)));
        }
    }
    debug_assert_eq!(edges.len() as u64, p.genus());

    // Half-size of the exterior loops along each axis: (s - t)/2 voxels
    // clear of the beam (exactly 0.5 units for depth t and unit s).
    let half = |axis: usize| (extent[axis] / 2.0 + (s - t) / 2.0) / unit;
    let mut interior = Vec::with_capacity(edges.len());
    let mut exterior = Vec::with_capacity(edges.len());
    for &(u, axis) in &edges {
        let mut v = u;
        v[axis] += 1;
        // Fundamental cycle u -> lca -> v along the tree, closed by the edge
        // v -> u, which it thus crosses in the -axis direction.
        let (pu, pv) = (path_to_root(u), path_to_root(v));
        let (mut iu, mut iv) = (pu.len() - 1, pv.len() - 1);
        while iu > 0 && iv > 0 && pu[iu - 1] == pv[iv - 1] {
            iu -= 1;
            iv -= 1;
        }
        let cycle: Vec<V3> = pu[..=iu]
            .iter()
            .chain(pv[..iv].iter().rev())
            .map(|&n| center(n))
            .collect();
        interior.push(cycle);

        // Square around the beam's midpoint, counterclockwise about -axis
        // (e1 x e2 = -axis) so that the cycle crossing along -axis links +1.
        let (cu, cv) = (center(u), center(v));
        let mid = [
            (cu[0] + cv[0]) / 2.0,
            (cu[1] + cv[1]) / 2.0,
            (cu[2] + cv[2]) / 2.0,
        ];
        let (e1, e2) = match axis {
            0 => (2, 1), // z x y = -x
            1 => (0, 2), // x x z = -y
            _ => (1, 0), // y x x = -z
        };
        let square = [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
            .iter()
            .map(|&(c1, c2)| {
                let mut q = mid;
                q[e1] += c1 * half(e1);
                q[e2] += c2 * half(e2);
                q
            })
            .collect();
        exterior.push(square);
    }
    (interior, exterior)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_match_formula() {
        for (a, b, c, s, t) in [
            (0, 0, 0, 3, 1),
            (1, 0, 0, 4, 2),
            (1, 1, 1, 4, 2),
            (2, 3, 0, 5, 2),
            (2, 2, 2, 4, 1),
            (3, 1, 2, 7, 3),
        ] {
            let p = GridParams {
                a,
                b,
                c,
                spacing: s,
                thickness: t,
            };
            let shape = lattice(&p);
            assert_eq!(shape.faces.len() as u64, p.triangle_count(), "{p:?}");
            assert_eq!(shape.positions.len() as u64, p.vertex_count(), "{p:?}");
            assert_eq!(shape.interior.len() as u64, p.genus());
        }
        assert_eq!(GridParams::lattice(4, 4, 4).genus(), 176);
        assert_eq!(GridParams::lattice(3, 3, 3).genus(), 81);
        assert_eq!(GridParams::lattice(2, 2, 2).genus(), 28);
        assert_eq!(GridParams::plate(3, 4).genus(), 12);
    }

    #[test]
    fn validation() {
        let ok = GridParams::lattice(2, 2, 2);
        assert!(ok.validate().is_ok());
        assert!(GridParams { thickness: 0, ..ok }.validate().is_err());
        assert!(GridParams { spacing: 3, ..ok }.validate().is_err());
        assert!(GridParams {
            spacing: 4,
            thickness: 2,
            ..ok
        }
        .validate()
        .is_ok());
        let huge = GridParams {
            a: 1000,
            b: 1000,
            c: 1000,
            ..ok
        };
        assert!(huge.validate().is_err());
        // Vertex count too large for PLY int indices, planes still small.
        let deep = GridParams {
            a: 30,
            b: 30,
            c: 100_000,
            ..ok
        };
        assert!(deep.validate().unwrap_err().0.contains("PLY"));
        let max = GridParams {
            a: u32::MAX,
            b: u32::MAX,
            c: u32::MAX,
            spacing: u32::MAX,
            thickness: u32::MAX - 2,
        };
        assert!(max.validate().is_err());
        assert_eq!(max.triangle_count(), u64::MAX);
    }
}
