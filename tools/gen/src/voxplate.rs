//! The voxel plate: a `W x W x T` slab with `k x k` square holes, in voxel
//! units, whose shortest handle and tunnel loops are known exactly (see
//! [`VoxPlateParams`]).

use crate::grid::{self, Voxels, MAX_PLANE_POINTS};
use crate::{GridParams, OptimalLoops, ParamError, Shape};

/// Parameters of [`voxplate`], in voxels: a `W x W x T` plate with `k x k`
/// square holes whose shortest handle and tunnel loops are known exactly.
///
/// # Geometry
///
/// With holes of `h x h` voxels, bars of width `w` between the holes and
/// around the border, and thickness `T`, the plate is `W = k h + (k + 1) w`
/// voxels wide. Writing `s = h + w`, the solid is `[0, W]^2 x [0, T]` minus the
/// holes `H_ij = [i s + w, (i + 1) s] x [j s + w, (j + 1) s]`, `0 <= i, j < k`:
/// `k + 1` rows of *x-bars* (`y` in `[j s, j s + w]`) crossing `k + 1` columns
/// of *y-bars* (`x` in `[i s, i s + w]`) at `w x w` junctions. Mesh units are
/// voxels: every unit boundary square of the voxel set is split into two
/// triangles (four unit edges and a diagonal of length `sqrt 2`).
///
/// The surface is extracted by the grid construction of [`crate::plate`] (a
/// single layer of `k x k` cells, spacing `s`, beam thickness `w`) with depth
/// `T` instead of `w` and without rescaling, so it is a closed, consistently
/// oriented 2-manifold of genus `k^2` for the same reasons, and the core
/// curves are built the same way: `interior` cycles along the bar centerlines
/// at height `T/2`, at least `min(w, T)/2 >= 0.5` voxels from the surface,
/// and `exterior` rectangles around the x-bars of the rows `j >= 1`, `h/2 >= 1`
/// voxels clear of the solid (noise up to amplitude 0.25 moves no vertex by
/// more than 0.5 voxels, so it keeps them on their side). The plate of
/// [`crate::plate`] is the case `T = w` scaled by `1/s`.
///
/// # Optimal loops
///
/// Let `M` be the surface, `I` the solid and `O` the outside. `H1(M)` is the
/// direct sum of `L_I` (classes bounding in `I`: handles) and `L_O` (bounding
/// in `O`: tunnels), both of rank `g = k^2` and Lagrangian for the
/// intersection form; `L_O` maps injectively to `H1(I)` and `L_I` to `H1(O)`.
/// The claims below hold for every closed curve on `M`, in particular for
/// every closed walk on the mesh graph (whose length is the sum of its
/// Euclidean edge lengths).
///
/// **Tunnels: `4h` each, `4h k^2` for a basis.** The rim of a hole,
/// `∂H_ij x {z0}` for an integer `z0` in `[0, T]`, is a closed walk of `4h`
/// unit edges (on the hole's wall, or its top or bottom rim) and bounds the
/// disk `H_ij x {z0}` in `O`. Pushed into `I`, the `k^2` rims are the loops
/// around the `k^2` faces of the planar grid graph of which `I` is a
/// thickening, a basis of `H1(I)`: they are independent. Conversely let `l`
/// be a closed curve on `M` that is nontrivial in `H1(I)` (every tunnel loop
/// is). In the basis of face loops `[l] = sum n_ij c_ij` with some
/// `n_ij != 0`. For any point `q` of the open square `H_ij`, the vertical line
/// through `q`, closed far from the plate, lies in `O` and links `c_ab`
/// exactly when `(a, b) = (i, j)`, so it links `l` `n_ij` times: the
/// projection of `l` to the `xy` plane winds `n_ij` times around every point
/// of the open square. The projection avoids that open square (no point of
/// `M` projects into it), and the nearest-point retraction of the plane minus
/// an open convex set onto its boundary is 1-Lipschitz, as is the projection;
/// so `l` is at least as long as a curve winding `n_ij` times along the
/// square's boundary, of length `>= 4h`.
///
/// **Handles: `2(w + T)` each, `2(w + T) k^2` for a basis.** The ring around
/// a bar between two junctions at an integer coordinate (say `x = x0` on an
/// x-bar, `x0` in `[i s + w, (i + 1) s]`) runs over the top (`w` unit edges),
/// down a wall (`T`), under the bottom (`w`) and up the other wall (`T`):
/// `2(w + T)`. It bounds the bar's cross-section in `I`. The rings of the
/// `k^2` x-bar segments of the rows `j >= 1` are each crossed by one interior
/// core only, that of their own (non-tree) edge, so they link the interior
/// cores as the identity matrix (up to sign) and are independent. Conversely
/// let `l` be a closed curve on `M` that is nontrivial in `H1(O)` (every
/// handle loop is). Then its intersection number with some rim
/// `τ_ij = ∂H_ij x {z0}` is nonzero: otherwise `l` would be orthogonal to the
/// `k^2` independent rims, hence (rationally) to `L_O`; writing
/// `l = l_I + l_O`, `l_I` would then be orthogonal to `L_O` (`L_O` is
/// Lagrangian) and to `L_I` (so is `L_I`), hence to all of `H1(M)`, and
/// Poincaré duality would give `l_I = 0`, `l` trivial in `H1(O)`. Now every
/// square at `L∞` distance `d` in `(0, w)` from `H_ij`, on the top face and
/// on the bottom face, is homotopic on `M` to `τ_ij` (across the face and down
/// or up the wall; such squares stay on the face, as the neighbouring holes
/// and the outer border are at `L∞` distance `w`), so it has the same nonzero
/// intersection number with `l` and `l` meets it. The `L∞` distance to
/// `H_ij` is 1-Lipschitz and takes every value of `(0, w)` on the part of `l`
/// on the top face, so that part has length `>= w`; likewise on the bottom
/// face. And `l` reaches both `z = 0` and `z = T`, so its `z` coordinate
/// varies by `>= 2T` along it, all of it on the walls (`z` is constant on the
/// top and bottom faces), where length is at least the variation of `z`. In
/// total `l` has length `>= 2w + 2T`.
///
/// So no shorter handle or tunnel exists, on the mesh graph or off it; a
/// basis of `g` independent handles (tunnels) has total length at least `g`
/// times the minimum, which the rings (rims) above attain. The tests confirm
/// both minima by an exhaustive shortest-cycle search on the mesh graph.
///
/// # Jitter
///
/// [`Shape::add_noise`] with amplitude `A` (the CLI's `--jitter A`, an alias
/// of `--noise`) moves each coordinate by at most `d = A e`, where the mean
/// edge length is `e = (4 + 2 sqrt 2)/6 ≈ 1.138` for every voxel plate. Each
/// edge length then changes by at most `2 sqrt(3) d`, and every edge is at
/// least 1 long, so every closed walk, and hence each optimum (the mesh graph
/// and the kind of each loop are unchanged by small noise), changes by a
/// factor within `1 ± 2 sqrt(3) A e ≈ 1 ± 3.94 A` (`± 7.9 %` at `A = 0.02`;
/// typical changes are far smaller). [`Shape::optimal`] keeps the unperturbed
/// values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VoxPlateParams {
    /// Holes per side: `k x k` holes, genus `k^2` (`k >= 1`).
    pub k: u32,
    /// Side `h` of each square hole (`>= 2`).
    pub hole: u32,
    /// Width `w` of the bars between the holes and around the border (`>= 1`).
    pub bar: u32,
    /// Thickness `T` of the plate (`>= 1`).
    pub thickness: u32,
}

impl Default for VoxPlateParams {
    /// `3 x 3` holes of `4 x 4`, bars 2 wide, 2 thick: a `20 x 20 x 2` plate
    /// of genus 9 and 1920 triangles.
    fn default() -> Self {
        VoxPlateParams {
            k: 3,
            hole: 4,
            bar: 2,
            thickness: 2,
        }
    }
}

impl VoxPlateParams {
    /// Width `W = k h + (k + 1) w` of the plate, in voxels (saturates at
    /// `u64::MAX`).
    pub fn width(&self) -> u64 {
        self.width_wide().try_into().unwrap_or(u64::MAX)
    }

    fn width_wide(&self) -> u128 {
        let (k, h, w) = (self.k as u128, self.hole as u128, self.bar as u128);
        k * h + (k + 1) * w
    }

    /// Genus `k^2`.
    pub fn genus(&self) -> u64 {
        self.k as u64 * self.k as u64
    }

    /// Unit boundary squares: `2 (W^2 - k^2 h^2) + 4 W T + 4 k^2 h T`
    /// (saturating: only extreme, invalid parameters reach the bound).
    fn quads(&self) -> u128 {
        let (w_all, g) = (self.width_wide(), self.genus() as u128);
        let (h, t) = (self.hole as u128, self.thickness as u128);
        let faces = w_all
            .saturating_mul(w_all)
            .saturating_sub(g * h * h)
            .saturating_mul(2);
        let walls = (4 * w_all).saturating_mul(t);
        let holes = (4 * g * h).saturating_mul(t);
        faces.saturating_add(walls).saturating_add(holes)
    }

    fn vertices_wide(&self) -> u128 {
        self.quads()
            .saturating_add(2)
            .saturating_sub(2 * self.genus() as u128)
    }

    /// Exact number of triangles of [`voxplate`], twice the number of unit
    /// boundary squares `2 (W^2 - k^2 h^2) + 4 W T + 4 k^2 h T` (saturates at
    /// `u64::MAX`).
    pub fn triangle_count(&self) -> u64 {
        self.quads()
            .saturating_mul(2)
            .try_into()
            .unwrap_or(u64::MAX)
    }

    /// Exact number of vertices of [`voxplate`]: squares `+ 2 - 2 k^2`
    /// (saturates at `u64::MAX`).
    pub fn vertex_count(&self) -> u64 {
        self.vertices_wide().try_into().unwrap_or(u64::MAX)
    }

    /// Length `2 (bar + thickness)` of a shortest handle loop: the ring
    /// around a bar's cross-section (see [`VoxPlateParams`] for why nothing
    /// shorter exists).
    pub fn optimal_handle(&self) -> f64 {
        2.0 * (self.bar as f64 + self.thickness as f64)
    }

    /// Length `4 hole` of a shortest tunnel loop: the rim of a hole.
    pub fn optimal_tunnel(&self) -> f64 {
        4.0 * self.hole as f64
    }

    /// Smallest total length of `k^2` independent handle loops,
    /// `k^2 * optimal_handle`.
    pub fn optimal_handle_total(&self) -> f64 {
        self.genus() as f64 * self.optimal_handle()
    }

    /// Smallest total length of `k^2` independent tunnel loops,
    /// `k^2 * optimal_tunnel`.
    pub fn optimal_tunnel_total(&self) -> f64 {
        self.genus() as f64 * self.optimal_tunnel()
    }

    /// The optimal lengths as recorded in [`Shape::optimal`].
    pub fn optimal(&self) -> OptimalLoops {
        OptimalLoops {
            handle: self.optimal_handle(),
            tunnel: self.optimal_tunnel(),
            handle_total: self.optimal_handle_total(),
            tunnel_total: self.optimal_tunnel_total(),
        }
    }

    /// Checks the parameters; [`voxplate`] panics with this error otherwise.
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.k < 1 {
            return Err(ParamError("voxplate: k must be at least 1".into()));
        }
        // Holes of 2 voxels leave the exterior cores a voxel clear.
        if self.hole < 2 {
            return Err(ParamError(format!(
                "voxplate: holes must be at least 2 voxels wide, got {}",
                self.hole
            )));
        }
        if self.bar < 1 || self.thickness < 1 {
            return Err(ParamError(
                "voxplate: bar width and thickness must be at least 1 voxel".into(),
            ));
        }
        let w = self.width_wide();
        let plane = (w + 1).saturating_mul(w + 1);
        if plane > MAX_PLANE_POINTS as u128 {
            return Err(ParamError(format!(
                "voxplate: a z plane has {plane} lattice points, more than {MAX_PLANE_POINTS}; reduce k, hole or bar"
            )));
        }
        let verts = self.vertices_wide();
        if verts > i32::MAX as u128 {
            return Err(ParamError(format!(
                "voxplate: {verts} vertices exceed the PLY int index range"
            )));
        }
        Ok(())
    }

    /// The voxel set: a single layer of the grid construction (valid sizes
    /// only: `hole + bar` fits in `u32` once the plane bound holds).
    fn voxels(&self) -> Voxels {
        Voxels {
            grid: GridParams {
                a: self.k,
                b: self.k,
                c: 0,
                spacing: self.hole + self.bar,
                thickness: self.bar,
            },
            depth: self.thickness,
            unit: 1,
        }
    }
}

/// The boundary of a `W x W x T` voxel plate with `k x k` square holes, genus
/// `k^2`, in voxel units, with its optimal loop lengths in
/// [`Shape::optimal`] and core curves as for [`crate::plate`]
/// (`Lk(interior[i], exterior[j]) = δ_ij`).
///
/// # Panics
/// If [`VoxPlateParams::validate`] fails.
pub fn voxplate(p: &VoxPlateParams) -> Shape {
    if let Err(e) = p.validate() {
        panic!("{e}");
    }
    let v = p.voxels();
    debug_assert_eq!(v.quads(), p.quads());
    let mut shape = grid::mesh("voxplate", &v);
    debug_assert_eq!(shape.genus as u64, p.genus());
    shape.optimal = Some(p.optimal());
    shape
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_match_the_grid_formula() {
        for (k, hole, bar, thickness) in [
            (1, 2, 1, 1),
            (1, 3, 2, 5),
            (2, 4, 2, 2),
            (3, 4, 2, 2),
            (3, 2, 3, 1),
            (5, 5, 1, 4),
        ] {
            let p = VoxPlateParams {
                k,
                hole,
                bar,
                thickness,
            };
            assert_eq!(p.voxels().quads(), p.quads(), "{p:?}");
            let s = voxplate(&p);
            assert_eq!(s.faces.len() as u64, p.triangle_count(), "{p:?}");
            assert_eq!(s.positions.len() as u64, p.vertex_count(), "{p:?}");
            assert_eq!(s.genus as u64, p.genus());
            assert_eq!(s.interior.len() as u64, p.genus());
        }
        // T = w is the plate, up to the 1/s scale.
        let p = VoxPlateParams {
            k: 2,
            hole: 3,
            bar: 2,
            thickness: 2,
        };
        let g = GridParams {
            spacing: 5,
            thickness: 2,
            ..GridParams::plate(2, 2)
        };
        assert_eq!(p.triangle_count(), g.triangle_count());
        assert_eq!(p.vertex_count(), g.vertex_count());
    }

    #[test]
    fn default_and_optima() {
        let p = VoxPlateParams::default();
        assert!(p.validate().is_ok());
        assert_eq!(p.width(), 20);
        assert_eq!(p.triangle_count(), 1920);
        assert_eq!(p.optimal_handle(), 8.0);
        assert_eq!(p.optimal_tunnel(), 16.0);
        assert_eq!(p.optimal_handle_total(), 72.0);
        assert_eq!(p.optimal_tunnel_total(), 144.0);
    }

    #[test]
    fn validation() {
        let ok = VoxPlateParams::default();
        for bad in [
            VoxPlateParams { k: 0, ..ok },
            VoxPlateParams { hole: 1, ..ok },
            VoxPlateParams { bar: 0, ..ok },
            VoxPlateParams { thickness: 0, ..ok },
            VoxPlateParams { k: 5000, ..ok },
            VoxPlateParams {
                k: u32::MAX,
                hole: u32::MAX,
                bar: u32::MAX,
                thickness: u32::MAX,
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
        let deep = VoxPlateParams {
            thickness: 100_000_000,
            ..ok
        };
        assert!(deep.validate().unwrap_err().0.contains("PLY"));
        let max = VoxPlateParams {
            k: u32::MAX,
            hole: u32::MAX,
            bar: u32::MAX,
            thickness: u32::MAX,
        };
        assert_eq!(max.triangle_count(), u64::MAX);
        assert_eq!(max.width(), u64::MAX);
        assert!(VoxPlateParams {
            k: 1,
            hole: 2,
            bar: 1,
            thickness: 1
        }
        .validate()
        .is_ok());
    }
}
