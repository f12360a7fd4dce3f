//! Generator of closed triangle surfaces with known genus and known core curves.
//!
//! `hantun` finds handle and tunnel loops of closed surfaces. To test it we need
//! surfaces whose answer is known independently of the code under test: this
//! crate builds them and records, for each surface of genus `g`,
//!
//! * `interior`: `g` closed polylines strictly inside the solid bounded by the
//!   surface, forming a basis of `H1(interior)`;
//! * `exterior`: `g` closed polylines strictly outside it, forming a basis of
//!   `H1(exterior)`;
//!
//! such that the linking number `Lk(interior[i], exterior[j])` is `δ_ij` (the
//! contract promised to users is `±δ_ij`; the generators actually orient the
//! curves so that it is `+δ_ij` with the sign convention of
//! [`check::linking_number`]). A handle loop of the surface (one that bounds
//! inside the solid) then links no exterior core and some interior core, a
//! tunnel loop (one that bounds outside) no interior core and some exterior
//! core, which is what later tests check.
//!
//! The crate deliberately does not depend on `hantun`: it is the oracle. The
//! [`check`] module holds the independent geometric predicates the tests use
//! (linking numbers, point-in-solid, manifoldness and topology).
//!
//! Shapes:
//! * [`torus`]: the standard `(u, v)` torus, genus 1;
//! * [`knot`]: a tube around a trefoil knot, genus 1;
//! * [`plate`]: a plate with `a x b` square holes, genus `a*b`;
//! * [`lattice`]: an `a x b x c` lattice of square beams, genus `E - V + 1` of
//!   the grid graph. It scales to tens of millions of triangles for benchmarks,
//!   and [`GridStream`] writes such a plate or lattice as PLY without holding
//!   it (memory: two planes of the voxel grid);
//! * [`voxplate`]: a `W x W x T` voxel plate with `k x k` square holes, genus
//!   `k^2`, in voxel units, with the lengths of its shortest handle and tunnel
//!   loops ([`Shape::optimal`]).

#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod check;
mod grid;
mod ply;
mod stream;
mod tube;
mod vec3;
mod voxplate;

pub use grid::{lattice, plate, GridParams};
pub use stream::GridStream;
pub use tube::{knot, torus, KnotParams, TorusParams};
pub use voxplate::{voxplate, VoxPlateParams};

use std::fmt;
use std::io::{self, Write};

/// A closed, consistently oriented triangle surface together with its genus and
/// its core curves.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    /// Shape family: `"torus"`, `"knot"`, `"plate"`, `"lattice"` or
    /// `"voxplate"`.
    pub name: String,
    /// Vertex positions.
    pub positions: Vec<[f64; 3]>,
    /// Triangles, consistently oriented with normals pointing out of the solid.
    pub faces: Vec<[u32; 3]>,
    /// Genus of the surface.
    pub genus: u32,
    /// Closed polylines (first point not repeated) strictly inside the solid,
    /// a basis of `H1(interior)`; `interior.len() == genus`.
    pub interior: Vec<Vec<[f64; 3]>>,
    /// Closed polylines strictly outside the solid, a basis of
    /// `H1(exterior)`; `exterior.len() == genus` and
    /// `Lk(interior[i], exterior[j]) = ±δ_ij`.
    pub exterior: Vec<Vec<[f64; 3]>>,
    /// The lengths of the shortest handle and tunnel loops on the mesh
    /// graph, when the generator knows them ([`voxplate`] only). They refer
    /// to the mesh as generated: [`Shape::rotate`] keeps them exact,
    /// [`Shape::add_noise`] leaves them unchanged although the true optima
    /// move (see [`VoxPlateParams`] for a bound).
    pub optimal: Option<OptimalLoops>,
}

/// Known optimal loop lengths of a shape, in mesh units.
///
/// A handle loop is a loop on the surface, nontrivial in its homology, that
/// bounds inside the solid; a tunnel loop one that bounds outside. Lengths
/// are sums of Euclidean edge lengths of closed walks on the mesh graph.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptimalLoops {
    /// Length of a shortest handle loop.
    pub handle: f64,
    /// Length of a shortest tunnel loop.
    pub tunnel: f64,
    /// Smallest total length of `genus` handle loops independent in
    /// `H1(surface)`.
    pub handle_total: f64,
    /// Smallest total length of `genus` tunnel loops independent in
    /// `H1(surface)`.
    pub tunnel_total: f64,
}

/// Invalid generator parameters, with a message fit for a command line user.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParamError(pub String);

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ParamError {}

/// A 3x3 rotation matrix, rows first.
type Mat3 = [[f64; 3]; 3];

/// Uniformly distributed random rotation (Shoemake's method: a uniformly
/// random unit quaternion from three uniform variates).
fn random_rotation(seed: u64) -> Mat3 {
    let mut rng = fastrand::Rng::with_seed(seed);
    let (u1, u2, u3) = (rng.f64(), rng.f64(), rng.f64());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let (x, y) = (a * (tau * u2).sin(), a * (tau * u2).cos());
    let (z, w) = (b * (tau * u3).sin(), b * (tau * u3).cos());
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn apply(m: &Mat3, p: [f64; 3]) -> [f64; 3] {
    let row = |r: &[f64; 3]| r[0] * p[0] + r[1] * p[1] + r[2] * p[2];
    [row(&m[0]), row(&m[1]), row(&m[2])]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Mean triangle edge length, accumulated face by face in one running sum,
/// so that [`Shape::mean_edge_length`] and the streamed writer
/// ([`GridStream`]) get the same bits from the same face sequence.
#[derive(Default)]
struct EdgeMean {
    sum: f64,
    faces: usize,
}

impl EdgeMean {
    /// Adds the three edges of the triangle with corners `p`.
    #[inline]
    fn add(&mut self, p: [[f64; 3]; 3]) {
        for k in 0..3 {
            self.sum += dist(p[k], p[(k + 1) % 3]);
        }
        self.faces += 1;
    }

    /// The mean; zero without faces.
    fn mean(&self) -> f64 {
        if self.faces == 0 {
            return 0.0;
        }
        self.sum / (3 * self.faces) as f64
    }
}

/// The vertex displacements of [`Shape::add_noise`], drawn vertex by vertex
/// in id order.
struct Jitter {
    d: f64,
    rng: fastrand::Rng,
}

impl Jitter {
    /// Displacements of at most `amplitude * mean_edge`; `None` when that is
    /// zero (the noise then changes nothing and draws nothing).
    fn new(amplitude: f64, mean_edge: f64, seed: u64) -> Option<Self> {
        let d = amplitude * mean_edge;
        (d != 0.0).then(|| Jitter {
            d,
            rng: fastrand::Rng::with_seed(seed),
        })
    }

    /// Displaces the next vertex.
    #[inline]
    fn displace(&mut self, p: &mut [f64; 3]) {
        for c in p.iter_mut() {
            *c += self.d * (2.0 * self.rng.f64() - 1.0);
        }
    }
}

impl Shape {
    /// Applies a uniformly random rotation about the origin, chosen
    /// deterministically from `seed`, to the positions and to the core curves.
    ///
    /// Rotations are proper (determinant +1), so orientation, embedding and
    /// linking numbers are preserved.
    pub fn rotate(&mut self, seed: u64) {
        let m = random_rotation(seed);
        for p in &mut self.positions {
            *p = apply(&m, *p);
        }
        for curve in self.interior.iter_mut().chain(self.exterior.iter_mut()) {
            for p in curve {
                *p = apply(&m, *p);
            }
        }
    }

    /// Mean length of the triangle edges (each undirected edge of a closed
    /// surface is counted twice, which does not change the mean). Zero for an
    /// empty mesh.
    pub fn mean_edge_length(&self) -> f64 {
        let mut mean = EdgeMean::default();
        for f in &self.faces {
            mean.add(f.map(|i| self.positions[i as usize]));
        }
        mean.mean()
    }

    /// Displaces every vertex by an independent uniform offset in `[-d, d]^3`,
    /// `d = amplitude * mean edge length`, deterministically from `seed`.
    ///
    /// The core curves are left unchanged: every generator keeps them at least
    /// about half an edge length (far more for the tube shapes) away from the
    /// surface, so small noise keeps them inside/outside. Amplitudes above
    /// about 0.3 may make triangles intersect (breaking the embedding) or move
    /// the surface across a core curve; the tests use 0.1.
    pub fn add_noise(&mut self, amplitude: f64, seed: u64) {
        if let Some(mut jitter) = Jitter::new(amplitude, self.mean_edge_length(), seed) {
            for p in &mut self.positions {
                jitter.displace(p);
            }
        }
    }

    /// Writes the surface as PLY: `binary_little_endian` unless `ascii`, with
    /// `float x, y, z` vertices and `list uchar int vertex_indices` faces.
    ///
    /// Positions are narrowed to `f32` as the format declares. The writer is
    /// buffered internally.
    pub fn write_ply<W: Write>(&self, w: W, ascii: bool) -> io::Result<()> {
        let mut w = io::BufWriter::with_capacity(ply::BUFFER, w);
        ply::header(
            &mut w,
            ascii,
            &self.name,
            self.genus,
            self.positions.len() as u64,
            self.faces.len() as u64,
        )?;
        for p in &self.positions {
            ply::vertex(&mut w, *p, ascii)?;
        }
        for f in &self.faces {
            ply::face(&mut w, *f, ascii)?;
        }
        w.flush()
    }

    /// The core curves as JSON:
    /// `{"shape":..,"genus":g,"interior":[[[x,y,z],..],..],"exterior":[..]}`,
    /// followed, when [`Shape::optimal`] is known, by `"optimal_handle"`,
    /// `"optimal_tunnel"`, `"optimal_handle_total"` and
    /// `"optimal_tunnel_total"` (numbers).
    pub fn cores_json(&self) -> String {
        #[derive(serde::Serialize)]
        struct Cores<'a> {
            shape: &'a str,
            genus: u32,
            interior: &'a [Vec<[f64; 3]>],
            exterior: &'a [Vec<[f64; 3]>],
            #[serde(skip_serializing_if = "Option::is_none")]
            optimal_handle: Option<f64>,
            #[serde(skip_serializing_if = "Option::is_none")]
            optimal_tunnel: Option<f64>,
            #[serde(skip_serializing_if = "Option::is_none")]
            optimal_handle_total: Option<f64>,
            #[serde(skip_serializing_if = "Option::is_none")]
            optimal_tunnel_total: Option<f64>,
        }
        let o = self.optimal.as_ref();
        serde_json::to_string(&Cores {
            shape: &self.name,
            genus: self.genus,
            interior: &self.interior,
            exterior: &self.exterior,
            optimal_handle: o.map(|o| o.handle),
            optimal_tunnel: o.map(|o| o.tunnel),
            optimal_handle_total: o.map(|o| o.handle_total),
            optimal_tunnel_total: o.map(|o| o.tunnel_total),
        })
        .expect("plain strings, integers and floats always serialize")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_orthonormal_and_proper() {
        for seed in 0..20 {
            let m = random_rotation(seed);
            for i in 0..3 {
                for j in 0..3 {
                    let d: f64 = (0..3).map(|k| m[i][k] * m[j][k]).sum();
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!((d - want).abs() < 1e-12);
                }
            }
            let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
            assert!((det - 1.0).abs() < 1e-12);
        }
        assert_eq!(random_rotation(5), random_rotation(5));
        assert_ne!(random_rotation(5), random_rotation(6));
    }
}
