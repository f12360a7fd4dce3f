//! Streamed PLY output of the plate and the lattice, for meshes too big to
//! hold: [`GridStream`].
//!
//! PLY wants every vertex before the first face, while the voxel mesher
//! ([`grid::mesh_into`]) interleaves them. Rather than spilling the faces to
//! a temporary file and appending them (as many bytes again on disk, and no
//! way to do it when writing to stdout), the writer runs the mesher twice:
//! it is deterministic and cheap next to the output itself, so pass 1 writes
//! the vertices and pass 2 the faces, each keeping only the mesher's two
//! planes of vertex ids. With noise, one more pass first measures the mean
//! edge length that [`Shape::add_noise`] scales the noise by. The header
//! goes first: the counts are known from the formulas ([`Voxels::vertices`],
//! [`Voxels::quads`]), and the passes check them.

use crate::grid::{self, GridParams, Point, Sink, Voxels};
use crate::{apply, ply, random_rotation, EdgeMean, Jitter, Mat3, Shape};
use std::io::{self, BufWriter, Write};

/// A plate or lattice written straight to PLY, never held in memory: the
/// bytes of [`GridStream::write_ply`] are those of [`Shape::write_ply`] on
/// [`crate::plate`] or [`crate::lattice`] of the same parameters after
/// [`Shape::rotate`] and then [`Shape::add_noise`], as set by
/// [`GridStream::rotate`] and [`GridStream::noise`].
///
/// Memory is two z planes of the voxel grid (`(A s + t + 1)(B s + t + 1)`
/// `u32`s each) and the output buffer, whatever the number of layers.
///
/// ```
/// use hantun_gen::{lattice, GridParams, GridStream};
///
/// let p = GridParams::lattice(2, 1, 1);
/// let mut streamed = Vec::new();
/// GridStream::lattice(&p).rotate(3).noise(0.1, 4).write_ply(&mut streamed, false).unwrap();
///
/// let mut shape = lattice(&p);
/// shape.rotate(3);
/// shape.add_noise(0.1, 4);
/// let mut held = Vec::new();
/// shape.write_ply(&mut held, false).unwrap();
/// assert_eq!(streamed, held);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct GridStream {
    name: &'static str,
    voxels: Voxels,
    rotate: Option<u64>,
    noise: Option<(f64, u64)>,
}

impl GridStream {
    /// The mesh of [`crate::lattice`]`(p)`.
    ///
    /// # Panics
    /// If [`GridParams::validate`] fails.
    pub fn lattice(p: &GridParams) -> Self {
        Self::new("lattice", p)
    }

    /// The mesh of [`crate::plate`]`(p)` (`p.c` is ignored).
    ///
    /// # Panics
    /// If [`GridParams::validate`] fails.
    pub fn plate(p: &GridParams) -> Self {
        Self::new("plate", &GridParams { c: 0, ..*p })
    }

    fn new(name: &'static str, p: &GridParams) -> Self {
        if let Err(e) = p.validate() {
            panic!("{e}");
        }
        GridStream {
            name,
            voxels: Voxels::of_grid(p),
            rotate: None,
            noise: None,
        }
    }

    /// Rotates as [`Shape::rotate`]`(seed)` does (replacing an earlier
    /// rotation); the rotation comes before any noise.
    pub fn rotate(mut self, seed: u64) -> Self {
        self.rotate = Some(seed);
        self
    }

    /// Adds noise as [`Shape::add_noise`]`(amplitude, seed)` does, after any
    /// rotation (replacing earlier noise).
    pub fn noise(mut self, amplitude: f64, seed: u64) -> Self {
        self.noise = Some((amplitude, seed));
        self
    }

    /// Shape family, `"plate"` or `"lattice"`.
    pub fn name(&self) -> &str {
        self.name
    }

    /// Genus of the surface.
    pub fn genus(&self) -> u32 {
        self.voxels.grid.genus() as u32
    }

    /// Number of vertices written.
    pub fn vertex_count(&self) -> u64 {
        self.voxels.vertices() as u64
    }

    /// Number of triangles written.
    pub fn face_count(&self) -> u64 {
        2 * self.voxels.quads() as u64
    }

    /// The core curves, as [`Shape::cores_json`] gives them for the same
    /// shape (rotated with it; noise does not move them).
    pub fn cores_json(&self) -> String {
        let (interior, exterior) = grid::cores(&self.voxels);
        // A shape without its mesh: only the curves are rotated and written.
        let mut cores = Shape {
            name: self.name.into(),
            positions: Vec::new(),
            faces: Vec::new(),
            genus: self.genus(),
            interior,
            exterior,
            optimal: None,
        };
        if let Some(seed) = self.rotate {
            cores.rotate(seed);
        }
        cores.cores_json()
    }

    /// Writes the surface as PLY, byte for byte what [`Shape::write_ply`]
    /// writes for the held shape (see [`GridStream`]). The writer is
    /// buffered internally.
    pub fn write_ply<W: Write>(&self, w: W, ascii: bool) -> io::Result<()> {
        let place = Place {
            inv: 1.0 / self.voxels.unit as f64,
            rotation: self.rotate.map(random_rotation),
        };
        let jitter = match self.noise {
            Some((amplitude, seed)) => {
                let mut mean = MeanPass {
                    place: &place,
                    mean: EdgeMean::default(),
                };
                grid::mesh_into(&self.voxels, &mut mean)?;
                Jitter::new(amplitude, mean.mean.mean(), seed)
            }
            None => None,
        };
        let (vertices, faces) = (self.vertex_count(), self.face_count());
        let mut w = BufWriter::with_capacity(ply::BUFFER, w);
        ply::header(&mut w, ascii, self.name, self.genus(), vertices, faces)?;
        let mut pass = VertexPass {
            w: &mut w,
            ascii,
            place: &place,
            jitter,
            count: 0,
        };
        grid::mesh_into(&self.voxels, &mut pass)?;
        check_count("vertices", pass.count, vertices)?;
        let mut pass = FacePass {
            w: &mut w,
            ascii,
            count: 0,
        };
        grid::mesh_into(&self.voxels, &mut pass)?;
        check_count("faces", pass.count, faces)?;
        w.flush()
    }
}

/// Guards the header: a count formula out of step with the mesher would
/// otherwise give a well-formed looking but corrupt file.
fn check_count(what: &str, written: u64, announced: u64) -> io::Result<()> {
    if written == announced {
        return Ok(());
    }
    Err(io::Error::other(format!(
        "internal error: wrote {written} {what}, the header announced {announced}"
    )))
}

/// Final position of a lattice point before noise: as generated, then
/// rotated, with the arithmetic of [`grid::mesh`] and [`Shape::rotate`].
struct Place {
    inv: f64,
    rotation: Option<Mat3>,
}

impl Place {
    #[inline]
    fn at(&self, pt: Point) -> [f64; 3] {
        let p = grid::position(pt, self.inv);
        match &self.rotation {
            Some(m) => apply(m, p),
            None => p,
        }
    }
}

/// Pass 0, with noise only: the mean edge length, summed in face order.
struct MeanPass<'a> {
    place: &'a Place,
    mean: EdgeMean,
}

impl Sink for MeanPass<'_> {
    #[inline]
    fn vertex(&mut self, _: Point) -> io::Result<()> {
        Ok(())
    }
    #[inline]
    fn quad(&mut self, _: [u32; 4], pts: [Point; 4], outward: bool) -> io::Result<()> {
        // Spelt out: `array::map` was not inlined in this hot path.
        let at = |k: usize| self.place.at(pts[k]);
        let p = [at(0), at(1), at(2), at(3)];
        for t in grid::quad_triangles(outward) {
            self.mean.add([p[t[0]], p[t[1]], p[t[2]]]);
        }
        Ok(())
    }
}

/// Pass 1: the vertices, in id order, with their noise drawn in that order.
struct VertexPass<'a, W: Write> {
    w: &'a mut W,
    ascii: bool,
    place: &'a Place,
    jitter: Option<Jitter>,
    count: u64,
}

impl<W: Write> Sink for VertexPass<'_, W> {
    #[inline]
    fn vertex(&mut self, pt: Point) -> io::Result<()> {
        let mut p = self.place.at(pt);
        if let Some(j) = &mut self.jitter {
            j.displace(&mut p);
        }
        self.count += 1;
        ply::vertex(self.w, p, self.ascii)
    }
    #[inline]
    fn quad(&mut self, _: [u32; 4], _: [Point; 4], _: bool) -> io::Result<()> {
        Ok(())
    }
}

/// Pass 2: the faces.
struct FacePass<'a, W: Write> {
    w: &'a mut W,
    ascii: bool,
    count: u64,
}

impl<W: Write> Sink for FacePass<'_, W> {
    #[inline]
    fn vertex(&mut self, _: Point) -> io::Result<()> {
        Ok(())
    }
    #[inline]
    fn quad(&mut self, ids: [u32; 4], _: [Point; 4], outward: bool) -> io::Result<()> {
        for t in grid::quad_triangles(outward) {
            ply::face(self.w, [ids[t[0]], ids[t[1]], ids[t[2]]], self.ascii)?;
        }
        self.count += 2;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The noise scale must match [`Shape::add_noise`]'s to the bit, which
    /// the written `f32`s alone would rarely show.
    #[test]
    fn mean_edge_length_is_bit_identical() {
        let p = GridParams {
            a: 2,
            b: 3,
            c: 1,
            spacing: 7,
            thickness: 3,
        };
        for (g, shape) in [
            (GridStream::lattice(&p), crate::lattice(&p)),
            (GridStream::plate(&p), crate::plate(&p)),
        ] {
            for seed in [None, Some(1), Some(2), Some(3), Some(4)] {
                let mean = |rotation: Option<Mat3>| {
                    let place = Place {
                        inv: 1.0 / g.voxels.unit as f64,
                        rotation,
                    };
                    let mut pass = MeanPass {
                        place: &place,
                        mean: EdgeMean::default(),
                    };
                    grid::mesh_into(&g.voxels, &mut pass).unwrap();
                    pass.mean.mean().to_bits()
                };
                let mut held = shape.clone();
                if let Some(seed) = seed {
                    held.rotate(seed);
                }
                let got = mean(seed.map(random_rotation));
                assert_eq!(got, held.mean_edge_length().to_bits(), "{seed:?}");
            }
        }
    }
}
