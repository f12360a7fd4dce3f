//! Tube surfaces around closed space curves: the torus and the trefoil knot.
//!
//! Both are built the same way: `n` rings of `m` points, ring `i` lying in the
//! normal plane of the centerline at sample `i`, spanned by an orthonormal frame
//! `(N_i, B_i)` with `B_i = T_i x N_i`. Consecutive rings are joined by quads
//! split into two triangles. The interior core is the centerline itself (the
//! exact centers of the polygonal cross-sections), the exterior core a meridian
//! circle around the tube in one ring plane, outside the tube.

use crate::{ParamError, Shape};
use std::f64::consts::TAU;

use crate::vec3::{add, cross, dot, normalize, scale, sub, V3};

/// Closed polyline sampled from a circle `center + radius (cos φ e1 + sin φ e2)`;
/// it turns counterclockwise about `e1 x e2`.
fn circle(center: V3, e1: V3, e2: V3, radius: f64, points: usize) -> Vec<V3> {
    (0..points)
        .map(|k| {
            let phi = TAU * k as f64 / points as f64;
            add(
                center,
                add(scale(e1, radius * phi.cos()), scale(e2, radius * phi.sin())),
            )
        })
        .collect()
}

/// Tube mesh: ring `i` is `centers[i] + radius (cos φ_j N_i + sin φ_j B_i)`
/// with `B_i = T_i x N_i`. The quad `(i,j), (i,j+1), (i+1,j+1), (i+1,j)` has
/// normal `∂φ x ∂t ∝ B x T = N` at `φ = 0`, i.e. it points out of the tube.
fn tube_mesh(
    centers: &[V3],
    normals: &[V3],
    binormals: &[V3],
    radius: f64,
    sides: usize,
) -> (Vec<V3>, Vec<[u32; 3]>) {
    let n = centers.len();
    let mut positions = Vec::with_capacity(n * sides);
    for i in 0..n {
        for j in 0..sides {
            let phi = TAU * j as f64 / sides as f64;
            let off = add(
                scale(normals[i], radius * phi.cos()),
                scale(binormals[i], radius * phi.sin()),
            );
            positions.push(add(centers[i], off));
        }
    }
    let id = |i: usize, j: usize| ((i % n) * sides + j % sides) as u32;
    let mut faces = Vec::with_capacity(2 * n * sides);
    for i in 0..n {
        for j in 0..sides {
            let (a, b, c, d) = (id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j));
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    (positions, faces)
}

/// Parameters of [`torus`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorusParams {
    /// Major radius `R`: distance from the axis (z) to the core circle.
    pub major: f64,
    /// Minor radius `r` of the tube. Must satisfy `0 < r < 0.8 R` so that the
    /// exterior core (radius `1.5 r`) clears the far side of the tube.
    pub minor: f64,
    /// Number of segments around the axis (`u`), at least 3.
    pub nu: u32,
    /// Number of segments around the tube (`v`), at least 3.
    pub nv: u32,
}

impl Default for TorusParams {
    fn default() -> Self {
        TorusParams {
            major: 1.0,
            minor: 0.4,
            nu: 64,
            nv: 32,
        }
    }
}

impl TorusParams {
    /// Checks the parameters; [`torus`] panics with this error otherwise.
    pub fn validate(&self) -> Result<(), ParamError> {
        let (big, small) = (self.major, self.minor);
        if !(big.is_finite() && big > 0.0) {
            return Err(ParamError(format!(
                "torus: major radius must be positive, got {big}"
            )));
        }
        if !(small.is_finite() && small > 0.0) {
            return Err(ParamError(format!(
                "torus: minor radius must be positive, got {small}"
            )));
        }
        // The exterior core is a circle of radius 1.5 r centred on the core
        // circle; it stays clear of the opposite side of the tube (at distance
        // 2R from its centre, radius r) only while 1.5 r < 2R - r.
        if 2.5 * small >= 2.0 * big {
            return Err(ParamError(format!(
                "torus: minor radius {small} too large for major radius {big} (need minor < 0.8 * major)"
            )));
        }
        if self.nu < 3 || self.nv < 3 {
            return Err(ParamError(format!(
                "torus: need at least 3 segments each way, got nu={} nv={}",
                self.nu, self.nv
            )));
        }
        if (self.nu as u64) * (self.nv as u64) > i32::MAX as u64 {
            return Err(ParamError(
                "torus: too many vertices for PLY int indices".into(),
            ));
        }
        Ok(())
    }
}

/// The standard torus of revolution about the z axis, genus 1.
///
/// Vertex `(i, j)` is `(R + r cos v) (cos u, sin u, 0) - r sin v ẑ` with
/// `u = 2πi/nu`, `v = 2πj/nv` (the `(u, v)` grid, with `v` measured so that
/// the frame `(radial, -ẑ)` is `(N, T x N)` of the tube construction).
/// Interior core: the core circle through the centres of the `nu` cross
/// sections. Exterior core: a circle of radius `1.5 r` around the tube in the
/// meridian plane `u = π/nu` (between two rings), oriented so that the linking
/// number with the core circle is +1.
///
/// # Panics
/// If [`TorusParams::validate`] fails.
pub fn torus(p: &TorusParams) -> Shape {
    if let Err(e) = p.validate() {
        panic!("{e}");
    }
    let nu = p.nu as usize;
    let (mut centers, mut normals, mut binormals) = (vec![], vec![], vec![]);
    for i in 0..nu {
        let u = TAU * i as f64 / nu as f64;
        let radial = [u.cos(), u.sin(), 0.0];
        centers.push(scale(radial, p.major));
        normals.push(radial);
        binormals.push([0.0, 0.0, -1.0]);
    }
    let (positions, faces) = tube_mesh(&centers, &normals, &binormals, p.minor, p.nv as usize);

    // Meridian between rings 0 and 1, where it is farthest from the mesh
    // vertices; the core's tangent there is T = (-sin u, cos u, 0) = ẑ x radial,
    // so the circle turns counterclockwise about T and links the core +1.
    let u0 = TAU * 0.5 / nu as f64;
    let radial = [u0.cos(), u0.sin(), 0.0];
    let meridian = circle(
        scale(radial, p.major),
        [0.0, 0.0, 1.0],
        radial,
        1.5 * p.minor,
        48,
    );
    Shape {
        name: "torus".into(),
        positions,
        faces,
        genus: 1,
        interior: vec![centers],
        exterior: vec![meridian],
        optimal: None,
    }
}

/// Parameters of [`knot`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KnotParams {
    /// Tube radius, in `(0, KnotParams::MAX_RADIUS]`.
    pub radius: f64,
    /// Number of rings along the knot, at least 64.
    pub segments: u32,
    /// Number of vertices per ring, at least 3.
    pub sides: u32,
}

impl Default for KnotParams {
    fn default() -> Self {
        KnotParams {
            radius: 0.25,
            segments: 256,
            sides: 16,
        }
    }
}

impl KnotParams {
    /// Largest accepted tube radius. Points of the trefoil centerline more
    /// than 1.5 apart along the curve are at least 1.21 apart in space (see
    /// the `strands_are_far_apart` test), and the tube (radius `r`) plus the
    /// exterior meridian (radius `2r`) need `3r` of that with some margin.
    pub const MAX_RADIUS: f64 = 0.35;

    /// Checks the parameters; [`knot`] panics with this error otherwise.
    pub fn validate(&self) -> Result<(), ParamError> {
        let r = self.radius;
        if !(r.is_finite() && r > 0.0 && r <= Self::MAX_RADIUS) {
            return Err(ParamError(format!(
                "knot: radius must be in (0, {}], got {r}",
                Self::MAX_RADIUS
            )));
        }
        // Fewer rings make the polygonal centerline cut corners enough to
        // eat into the clearance between strands.
        if self.segments < 64 {
            return Err(ParamError(format!(
                "knot: need at least 64 segments, got {}",
                self.segments
            )));
        }
        if self.sides < 3 {
            return Err(ParamError(format!(
                "knot: need at least 3 sides, got {}",
                self.sides
            )));
        }
        if (self.segments as u64) * (self.sides as u64) > i32::MAX as u64 {
            return Err(ParamError(
                "knot: too many vertices for PLY int indices".into(),
            ));
        }
        Ok(())
    }
}

/// The trefoil centerline `(sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t)`.
fn trefoil(t: f64) -> V3 {
    [
        t.sin() + 2.0 * (2.0 * t).sin(),
        t.cos() - 2.0 * (2.0 * t).cos(),
        -(3.0 * t).sin(),
    ]
}

/// Derivative of [`trefoil`].
fn trefoil_tangent(t: f64) -> V3 {
    [
        t.cos() + 4.0 * (2.0 * t).cos(),
        -t.sin() + 4.0 * (2.0 * t).sin(),
        -3.0 * (3.0 * t).cos(),
    ]
}

/// Transports the normal `r` from sample `(x0, t0)` to `(x1, t1)` by the
/// double reflection method (Wang, Jüttler, Zheng, Liu 2008), a second order
/// accurate rotation-minimizing frame.
fn transport(x0: V3, t0: V3, r: V3, x1: V3, t1: V3) -> V3 {
    let v1 = sub(x1, x0);
    let c1 = dot(v1, v1);
    let r_l = sub(r, scale(v1, 2.0 * dot(v1, r) / c1));
    let t_l = sub(t0, scale(v1, 2.0 * dot(v1, t0) / c1));
    let v2 = sub(t1, t_l);
    let c2 = dot(v2, v2);
    if c2 < 1e-300 {
        return normalize(r_l);
    }
    normalize(sub(r_l, scale(v2, 2.0 * dot(v2, r_l) / c2)))
}

/// Signed angle that rotates unit vector `a` onto unit vector `b` about the
/// unit axis `t` (both perpendicular to `t`).
fn angle_about(a: V3, b: V3, t: V3) -> f64 {
    dot(cross(a, b), t).atan2(dot(a, b))
}

/// Closed rotation-minimizing frame along a closed sampled curve: transports
/// a normal around the loop, measures the holonomy `θ` (the angle between the
/// transported and the initial normal), and rotates the normal at sample `i`
/// by `θ i / n` so the frame closes up. Every step then carries the same
/// extra twist `θ / n`, so there is no seam. Returns `(N_i, B_i)`.
fn closed_frame(points: &[V3], tangents: &[V3]) -> (Vec<V3>, Vec<V3>) {
    let n = points.len();
    let t0 = tangents[0];
    // Any normal to start with: the axis least aligned with T_0, projected.
    let axis = if t0[0].abs() <= t0[1].abs() && t0[0].abs() <= t0[2].abs() {
        [1.0, 0.0, 0.0]
    } else if t0[1].abs() <= t0[2].abs() {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    let mut normals = Vec::with_capacity(n);
    normals.push(normalize(sub(axis, scale(t0, dot(axis, t0)))));
    for i in 1..=n {
        let r = transport(
            points[i - 1],
            tangents[i - 1],
            normals[i - 1],
            points[i % n],
            tangents[i % n],
        );
        normals.push(r);
    }
    let back = normals.pop().expect("n + 1 normals");
    let theta = angle_about(back, normals[0], t0);
    let mut binormals = Vec::with_capacity(n);
    for i in 0..n {
        let t = tangents[i];
        let a = theta * i as f64 / n as f64;
        let b0 = cross(t, normals[i]);
        let nr = add(scale(normals[i], a.cos()), scale(b0, a.sin()));
        normals[i] = nr;
        binormals.push(cross(t, nr));
    }
    (normals, binormals)
}

/// Samples of the trefoil: positions and unit tangents at `t = 2πi/n`.
fn trefoil_samples(n: usize) -> (Vec<V3>, Vec<V3>) {
    (0..n)
        .map(|i| {
            let t = TAU * i as f64 / n as f64;
            (trefoil(t), normalize(trefoil_tangent(t)))
        })
        .unzip()
}

/// A tube of radius `radius` around the trefoil
/// `(sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t)`, genus 1.
///
/// The rings follow a closed rotation-minimizing frame, so the tube neither
/// twists nor has a seam. Interior core: the centerline samples (the ring
/// centres). Exterior core: a circle of radius `2 r` in the plane of ring 0,
/// around the tube, oriented to link the centerline +1; ring 0 sits at a
/// crossing-free stretch (the nearest other strand is more than 1.4 away).
///
/// # Panics
/// If [`KnotParams::validate`] fails.
pub fn knot(p: &KnotParams) -> Shape {
    if let Err(e) = p.validate() {
        panic!("{e}");
    }
    let n = p.segments as usize;
    let (centers, tangents) = trefoil_samples(n);
    let (normals, binormals) = closed_frame(&centers, &tangents);
    let (positions, faces) = tube_mesh(&centers, &normals, &binormals, p.radius, p.sides as usize);
    // N x B = T: counterclockwise about the tangent, so Lk = +1.
    let meridian = circle(centers[0], normals[0], binormals[0], 2.0 * p.radius, 48);
    Shape {
        name: "knot".into(),
        positions,
        faces,
        genus: 1,
        interior: vec![centers],
        exterior: vec![meridian],
        optimal: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn norm(a: V3) -> f64 {
        dot(a, a).sqrt()
    }

    #[test]
    fn strands_are_far_apart() {
        // Fine samples of the centerline with their arc-length positions.
        let n = 2048;
        let (pts, _) = trefoil_samples(n);
        let mut arc = vec![0.0];
        for i in 0..n {
            let d = norm(sub(pts[(i + 1) % n], pts[i]));
            arc.push(arc[i] + d);
        }
        let len = arc[n];
        let mut min_far = f64::INFINITY;
        for i in 0..n {
            for j in i + 1..n {
                let a = (arc[j] - arc[i]).min(len - (arc[j] - arc[i]));
                if a >= 1.5 {
                    min_far = min_far.min(norm(sub(pts[i], pts[j])));
                }
            }
        }
        // Strands more than 1.5 apart along the curve are > 1.2 apart in
        // space, which leaves room for the tube (r) and the meridian (2r)
        // of the largest accepted radius, with margin.
        assert!(min_far > 1.2, "min distance between strands {min_far}");
        assert!(3.0 * KnotParams::MAX_RADIUS + 0.1 < min_far);
        // Locally the tube does not fold over itself: the radius of
        // curvature (>= 1.28) exceeds the meridian radius 2r.
        let mut kappa_max: f64 = 0.0;
        for i in 0..n {
            let t = TAU * i as f64 / n as f64;
            let d1 = trefoil_tangent(t);
            let d2 = [
                -t.sin() - 8.0 * (2.0 * t).sin(),
                -t.cos() + 8.0 * (2.0 * t).cos(),
                9.0 * (3.0 * t).sin(),
            ];
            kappa_max = kappa_max.max(norm(cross(d1, d2)) / norm(d1).powi(3));
        }
        assert!(
            2.0 * KnotParams::MAX_RADIUS * kappa_max < 0.6,
            "kappa {kappa_max}"
        );
        // The meridian's ring (t = 0) is farther than average from the
        // other strands.
        let c0 = pts[0];
        for j in 0..n {
            let a = arc[j].min(len - arc[j]);
            if a >= 1.5 {
                assert!(norm(sub(pts[j], c0)) > 1.4);
            }
        }
    }

    #[test]
    fn frame_closes_without_seam() {
        for n in [64, 100, 256] {
            let (pts, tan) = trefoil_samples(n);
            let (normals, binormals) = closed_frame(&pts, &tan);
            let mut twists = vec![];
            for i in 0..n {
                let k = (i + 1) % n;
                assert!(dot(normals[i], tan[i]).abs() < 1e-12);
                assert!((norm(normals[i]) - 1.0).abs() < 1e-12);
                assert!((norm(binormals[i]) - 1.0).abs() < 1e-12);
                let moved = transport(pts[i], tan[i], normals[i], pts[k], tan[k]);
                twists.push(angle_about(moved, normals[k], tan[k]));
            }
            // The extra twist per step is the same everywhere, including the
            // step that closes the loop.
            let first = twists[0];
            for (i, tw) in twists.iter().enumerate() {
                assert!((tw - first).abs() < 1e-9, "n={n} step {i}: {tw} vs {first}");
            }
            assert!(first.abs() < TAU / n as f64 * 3.0);
        }
    }
}
