//! Pictures of the loops: the mesh shaded on the CPU, with the handles and tunnels drawn on
//! it (`hantun render`).
//!
//! Why a software rasterizer: a picture must come out of a server, a container or CI, where
//! there is no GPU and no window, and the same input must give the same bytes everywhere.
//!
//! How a picture is made:
//! - **Views.** `views` orthographic cameras circle the *up* axis ([`RenderOptions::up`]:
//!   `y` by default, or the thin axis of a flat mesh) at
//!   [`RenderOptions::elevation`] degrees above the horizontal plane; view `k` looks from
//!   azimuth `45° + k · 360° / views`, measured from the first horizontal axis (`x` for up
//!   `z`, `z` for up `y`, `y` for up `x`) toward the second. Each camera is fitted to the
//!   mesh's extent on its screen, so the whole mesh fills every view.
//! - **Tiles.** The views are tiles of one image, laid out in `cols x rows` (row-major), the
//!   grid whose tiles have the largest smaller side (ties: fewer rows), centered; 1200 x 400
//!   with 3 views is three 400 x 400 tiles in a row.
//! - **Surface.** Triangles are rasterized into a z-buffer at twice the resolution (2 x 2
//!   supersampling, averaged at the end: anti-aliased edges and lines), shaded with
//!   interpolated vertex normals, two-sided (inward-oriented meshes look the same), by a
//!   fixed light from the upper left (Lambert plus a little Blinn-Phong highlight).
//! - **Loops.** Every edge of a loop is a capsule of a few pixels' width with a darker rim.
//!   Each pixel of it is depth-tested against the surface's z-buffer, with a bias of a few
//!   line widths (the loop lies *on* the surface): where it is in front it is drawn in full
//!   color, where the surface hides it a thinner core is blended in faintly, so hidden parts
//!   show through without covering the surface. Handles are [`HANDLE_COLOR`] (orange),
//!   tunnels [`TUNNEL_COLOR`] (blue): the Okabe-Ito pair, told apart under the common
//!   color-vision deficiencies.
//! - **Legend.** The counts of handles and tunnels and the genus, in a strip at the bottom
//!   of the image ([`legend_height`]), in a built-in bitmap font.
//!
//! Determinism: each tile is drawn by one thread, triangles and loops in file order, and the
//! tiles are joined in order, so the pixels (and the PNG, encoded with fixed settings) are
//! the same at any thread count.

mod font;
mod legend;

use std::path::Path;

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::geometry::{add, cross, dot, scale, sub, V3};
use crate::mesh::Mesh;
use crate::schema::{Family, ParsedLoops, HANDLE_COLOR, TUNNEL_COLOR};
pub use legend::legend_height;
use legend::{draw_legend, legend_scale};

/// The background color.
pub const BACKGROUND: [u8; 3] = [255, 255, 255];

/// The largest width or height accepted.
pub const MAX_SIDE: u32 = 8192;
/// The most pixels accepted (width x height).
pub const MAX_PIXELS: u64 = 1 << 24;
/// The most views accepted.
pub const MAX_VIEWS: u32 = 16;

/// A coordinate axis, for [`RenderOptions::up`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

/// What to draw and how large.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Views around the up axis, tiled in the image.
    pub views: u32,
    /// The axis the cameras circle; `None`: `y`, unless the mesh is flat (the smallest
    /// extent of its bounding box is under a third of the largest), then its thin axis.
    pub up: Option<Axis>,
    /// Height of the cameras above the horizontal plane, in degrees (-90 to 90).
    pub elevation: f64,
    /// Draw the legend (counts and genus).
    pub legend: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 1200,
            height: 400,
            views: 3,
            up: None,
            elevation: 30.0,
            legend: true,
        }
    }
}

impl RenderOptions {
    /// Checks the sizes and angles.
    ///
    /// # Errors
    /// [`Error::Options`] for a side of 0 or more than [`MAX_SIDE`], more than
    /// [`MAX_PIXELS`] pixels, 0 or more than [`MAX_VIEWS`] views, tiles smaller than
    /// 16 x 16 pixels, or an elevation that is not a number in -90..=90.
    pub fn validate(&self) -> Result<()> {
        let bad = |s: String| Err(Error::Options(s));
        if self.width == 0 || self.height == 0 || self.width > MAX_SIDE || self.height > MAX_SIDE {
            return bad(format!(
                "image size {}x{}: each side must be 1 to {MAX_SIDE} pixels",
                self.width, self.height
            ));
        }
        if self.width as u64 * self.height as u64 > MAX_PIXELS {
            return bad(format!(
                "image size {}x{}: at most {MAX_PIXELS} pixels",
                self.width, self.height
            ));
        }
        if self.views == 0 || self.views > MAX_VIEWS {
            return bad(format!("--views {}: must be 1 to {MAX_VIEWS}", self.views));
        }
        let (_, _, tw, th) = grid(
            self.width,
            self.height - legend_height(self).min(self.height),
            self.views,
        );
        if tw < 16 || th < 16 {
            return bad(format!(
                "image size {}x{} with {} views: tiles of {tw}x{th} pixels are too small (at least 16x16)",
                self.width, self.height, self.views
            ));
        }
        if !(self.elevation.is_finite() && (-90.0..=90.0).contains(&self.elevation)) {
            return bad(format!(
                "elevation {}: must be -90 to 90 degrees",
                self.elevation
            ));
        }
        Ok(())
    }
}

/// An RGB image, 8 bits per channel, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` pixels of 3 bytes (red, green, blue), row by row.
    pub rgb: Vec<u8>,
}

impl Image {
    fn new(width: u32, height: u32, fill: [u8; 3]) -> Image {
        let n = width as usize * height as usize;
        let mut rgb = Vec::with_capacity(n * 3);
        for _ in 0..n {
            rgb.extend_from_slice(&fill);
        }
        Image { width, height, rgb }
    }

    /// The pixel at column `x`, row `y` (row 0 is the top).
    ///
    /// # Panics
    /// If `(x, y)` is outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        assert!(x < self.width && y < self.height, "pixel out of range");
        let i = (y as usize * self.width as usize + x as usize) * 3;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    fn put(&mut self, x: usize, y: usize, c: [u8; 3]) {
        let i = (y * self.width as usize + x) * 3;
        self.rgb[i..i + 3].copy_from_slice(&c);
    }

    /// The image as a PNG file (RGB, 8 bits, fixed compression settings: the same image
    /// gives the same bytes).
    ///
    /// # Errors
    /// [`Error::Internal`] if the encoder fails (it writes to memory, so it should not).
    pub fn to_png(&self) -> Result<Vec<u8>> {
        let err = |e: png::EncodingError| Error::Internal(format!("PNG encoding: {e}"));
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::High);
        let mut w = enc.write_header().map_err(err)?;
        w.write_image_data(&self.rgb).map_err(err)?;
        w.finish().map_err(err)?;
        Ok(out)
    }
}

/// The grid of the views: `(cols, rows, tile width, tile height)`.
fn grid(width: u32, height: u32, views: u32) -> (u32, u32, u32, u32) {
    let mut best = (views, 1, width / views, height);
    for rows in 1..=views {
        let cols = views.div_ceil(rows);
        let (tw, th) = (width / cols, height / rows);
        if tw.min(th) > best.2.min(best.3) {
            best = (cols, rows, tw, th);
        }
    }
    best
}

/// A view tile's place in the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tile {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
}

/// Where each view goes in the image, in view order: the grid of tiles fills the image
/// above the legend's strip ([`legend_height`]), centered.
pub fn tiles(options: &RenderOptions) -> Vec<Tile> {
    let area = options.height.saturating_sub(legend_height(options));
    let (cols, rows, tw, th) = grid(options.width, area, options.views);
    let x0 = (options.width - cols * tw) / 2;
    let y0 = (area - rows * th) / 2;
    (0..options.views)
        .map(|k| Tile {
            x: x0 + (k % cols) * tw,
            y: y0 + (k / cols) * th,
            width: tw,
            height: th,
        })
        .collect()
}

fn normalize(a: V3) -> V3 {
    let l = dot(a, a).sqrt();
    if l > 0.0 {
        scale(a, 1.0 / l)
    } else {
        a
    }
}
fn finite(p: V3) -> bool {
    p.iter().all(|c| c.is_finite())
}

/// The orthographic camera of one view: screen right, screen up, toward the viewer.
struct Camera {
    center: V3,
    right: V3,
    up: V3,
    toward: V3,
    /// Supersampled pixels per world unit.
    scale: f64,
    /// The middle of the mesh's extent along `right` and `up`.
    mid: [f64; 2],
    /// Supersampled tile size.
    w: usize,
    h: usize,
}

impl Camera {
    /// Screen position (supersampled pixels, y down) and depth (larger is nearer).
    fn project(&self, p: V3) -> [f32; 3] {
        let d = sub(p, self.center);
        [
            (self.w as f64 / 2.0 + (dot(d, self.right) - self.mid[0]) * self.scale) as f32,
            (self.h as f64 / 2.0 - (dot(d, self.up) - self.mid[1]) * self.scale) as f32,
            dot(d, self.toward) as f32,
        ]
    }
}

/// Supersampling factor per side.
const SS: usize = 2;

/// Cosine of the angle between a vertex normal and a face normal beyond which the face is
/// shaded flat at that corner (about 35 degrees).
const CREASE_COS: f32 = 0.82;

/// Loops to draw: family and closed walks, with indices checked against the mesh.
struct Overlay<'a> {
    family: Family,
    cycles: &'a [Vec<u32>],
}

/// Renders `mesh` with the loops of `loops` drawn on it.
///
/// The genus of the legend is the sum of the `components` list's genera when the file has
/// one, else the mesh's genus by [`crate::topology::analyze`].
///
/// # Errors
/// [`Error::Options`] for options that [`RenderOptions::validate`] refuses or a mesh
/// without a finite vertex; [`Error::Loops`] for a loop vertex that is not a vertex of the
/// mesh.
///
/// # Example
/// ```
/// use hantun::{input, render, schema};
/// // A tetrahedron with one "loop" around three of its vertices.
/// let off = b"OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";
/// let mesh = input::read_bytes(off, "tetra.off".as_ref(), None)?;
/// let json = br#"{"handles": [{"component": 0, "vertices": [1, 2, 3]}], "tunnels": []}"#;
/// let loops = schema::ParsedLoops::parse(json, "l.json".as_ref())?;
/// let options = render::RenderOptions { width: 300, height: 100, ..Default::default() };
/// let image = render::render(&mesh, &loops, &options)?;
/// assert_eq!((image.width, image.height), (300, 100));
/// assert!(image.rgb.chunks(3).any(|p| p == schema::HANDLE_COLOR));
/// let png = image.to_png()?;
/// assert_eq!(&png[1..4], b"PNG");
/// # Ok::<(), hantun::Error>(())
/// ```
pub fn render(mesh: &Mesh, loops: &ParsedLoops, options: &RenderOptions) -> Result<Image> {
    options.validate()?;
    let n = mesh.positions.len();
    let mut overlays = Vec::with_capacity(loops.loops.len());
    for l in &loops.loops {
        for (i, c) in l.cycles.iter().enumerate() {
            if let Some(&v) = c.iter().find(|&&v| v as usize >= n) {
                return Err(Error::Loops {
                    path: loops.path.clone(),
                    what: format!(
                        "{}: vertex {v} is out of range (the mesh has {n} vertices)",
                        l.cycle_name(i)
                    ),
                });
            }
        }
        overlays.push(Overlay {
            family: l.family,
            cycles: &l.cycles,
        });
    }
    let positions: &[V3] = &mesh.positions;
    let triangles: &[[u32; 3]] = &mesh.triangles;
    // The bounding box and sphere of the finite vertices.
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in positions.iter().filter(|p| finite(**p)) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if lo[0] > hi[0] {
        return Err(Error::Options(
            "the mesh has no vertex with finite coordinates to render".into(),
        ));
    }
    let center = scale(add(lo, hi), 0.5);
    let radius = positions
        .iter()
        .filter(|p| finite(**p))
        .map(|&p| dot(sub(p, center), sub(p, center)))
        .fold(0.0f64, f64::max)
        .sqrt();
    let radius = if radius > 0.0 { radius } else { 1.0 };
    let up = options.up.unwrap_or_else(|| default_up(sub(hi, lo)));
    let normals = vertex_normals(positions, triangles);
    let tiles = tiles(options);
    let (tw, th) = (tiles[0].width as usize, tiles[0].height as usize);
    let pictures: Vec<Vec<u8>> = (0..options.views)
        .into_par_iter()
        .map(|k| {
            let cam = camera(
                positions,
                up,
                options.elevation,
                k,
                options.views,
                center,
                radius,
                tw,
                th,
            );
            draw_view(&cam, positions, triangles, &normals, &overlays)
        })
        .collect();
    let mut image = Image::new(options.width, options.height, BACKGROUND);
    for (tile, pic) in tiles.iter().zip(&pictures) {
        for y in 0..th {
            let row = &pic[y * tw * 3..(y + 1) * tw * 3];
            let at = ((tile.y as usize + y) * options.width as usize + tile.x as usize) * 3;
            image.rgb[at..at + tw * 3].copy_from_slice(row);
        }
    }
    // A thin separator between tiles.
    for tile in tiles.iter().skip(1) {
        let (x, y) = (tile.x as usize, tile.y as usize);
        if tile.x > 0 {
            for yy in y + th / 20..y + th - th / 20 {
                image.put(x, yy, [225, 225, 225]);
            }
        }
    }
    if options.legend {
        let genus = match &loops.components {
            Some(c) => Some(c.iter().map(|&(_, g)| g).sum::<u64>()),
            None => crate::topology::analyze(mesh).genus,
        };
        let count = |f: Family| loops.loops.iter().filter(|l| l.family == f).count();
        draw_legend(
            &mut image,
            legend_scale(options),
            legend_height(options) as usize,
            count(Family::Handle),
            count(Family::Tunnel),
            genus,
        );
    }
    Ok(image)
}

/// [`render`], then the PNG written atomically to `path` (`-`: standard output).
///
/// # Errors
/// As [`render`]; [`Error::Write`] when the file cannot be written.
pub fn render_to_file(
    mesh: &Mesh,
    loops: &ParsedLoops,
    options: &RenderOptions,
    path: &Path,
) -> Result<()> {
    let png = render(mesh, loops, options)?.to_png()?;
    crate::output::write_atomic(path, &png)
}

/// The default up axis for a bounding box of extents `ext`: `y`, the usual up of scanned
/// and modelled meshes, unless the mesh is flat (its smallest extent under a third of its
/// largest), then the thin axis, so that the views look onto its face.
fn default_up(ext: V3) -> Axis {
    let min = ext[0].min(ext[1]).min(ext[2]);
    let max = ext[0].max(ext[1]).max(ext[2]);
    if min >= max / 3.0 {
        Axis::Y
    } else if ext[0] == min {
        Axis::X
    } else if ext[1] == min {
        Axis::Y
    } else {
        Axis::Z
    }
}

#[allow(clippy::too_many_arguments)]
fn camera(
    positions: &[V3],
    up: Axis,
    elevation: f64,
    k: u32,
    views: u32,
    center: V3,
    radius: f64,
    tw: usize,
    th: usize,
) -> Camera {
    let e = |i: usize| {
        let mut v = [0.0; 3];
        v[i] = 1.0;
        v
    };
    let (a, b, u) = match up {
        Axis::Z => (e(0), e(1), e(2)),
        Axis::Y => (e(2), e(0), e(1)),
        Axis::X => (e(1), e(2), e(0)),
    };
    let az = (45.0 + k as f64 * 360.0 / views as f64).to_radians();
    let el = elevation.to_radians();
    let toward = add(
        scale(add(scale(a, az.cos()), scale(b, az.sin())), el.cos()),
        scale(u, el.sin()),
    );
    // Looking straight down the up axis, the screen's up is the first horizontal axis.
    let right = if el.cos().abs() < 1e-9 {
        normalize(cross(a, toward))
    } else {
        normalize(cross(u, toward))
    };
    let screen_up = cross(toward, right);
    let (w, h) = (tw * SS, th * SS);
    // Fit the mesh's extent on screen into the tile, with a margin; a flat view of a flat
    // mesh falls back to the bounding sphere.
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in positions.iter().filter(|p| finite(**p)) {
        let d = sub(*p, center);
        for (k, axis) in [right, screen_up].into_iter().enumerate() {
            let x = dot(d, axis);
            lo[k] = lo[k].min(x);
            hi[k] = hi[k].max(x);
        }
    }
    let ext = [
        (hi[0] - lo[0]).max(1e-9 * radius),
        (hi[1] - lo[1]).max(1e-9 * radius),
    ];
    let scale = (0.92 * w as f64 / ext[0]).min(0.92 * h as f64 / ext[1]);
    Camera {
        center,
        right,
        up: screen_up,
        toward,
        scale,
        mid: [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0],
        w,
        h,
    }
}

/// Area-weighted vertex normals (in the mesh's orientation; shading is two-sided).
fn vertex_normals(positions: &[V3], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut acc = vec![[0.0f64; 3]; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        let n = cross(sub(b, a), sub(c, a));
        if !finite(n) {
            continue;
        }
        for &v in t {
            acc[v as usize] = add(acc[v as usize], n);
        }
    }
    acc.into_iter()
        .map(|n| {
            let n = normalize(n);
            [n[0] as f32, n[1] as f32, n[2] as f32]
        })
        .collect()
}

/// What a pixel of loop shows: `0` nothing; else `1 + 2 * family + rim`.
type Kind = u8;

fn kind(family: Family, rim: bool) -> Kind {
    1 + 2 * (family == Family::Tunnel) as u8 + rim as u8
}

fn kind_color(k: Kind) -> [f32; 3] {
    let c = if (k - 1) / 2 == 0 {
        HANDLE_COLOR
    } else {
        TUNNEL_COLOR
    };
    let f = if (k - 1) % 2 == 1 { 0.5 } else { 1.0 };
    c.map(|x| x as f32 / 255.0 * f)
}

/// The nearest loop fragment at a pixel; a core beats a rim whatever their depths, so that
/// a loop's own outline never cuts across it at a bend.
#[derive(Clone, Copy)]
struct Fragment {
    depth: f32,
    kind: Kind,
}

impl Fragment {
    const NONE: Fragment = Fragment {
        depth: f32::NEG_INFINITY,
        kind: 0,
    };
    fn offer(&mut self, depth: f32, kind: Kind) {
        let core = |k: Kind| k != 0 && (k - 1) % 2 == 0;
        let better = self.kind == 0
            || (core(kind) && !core(self.kind))
            || (core(kind) == core(self.kind) && depth > self.depth);
        if better {
            *self = Fragment { depth, kind };
        }
    }
}

/// Draws one view at the supersampled size and returns its pixels at the tile size.
fn draw_view(
    cam: &Camera,
    positions: &[V3],
    triangles: &[[u32; 3]],
    normals: &[[f32; 3]],
    overlays: &[Overlay],
) -> Vec<u8> {
    let screen: Vec<[f32; 3]> = positions.iter().map(|&p| cam.project(p)).collect();
    let surface = SurfaceBuffer::draw(cam, &screen, positions, triangles, normals);
    let loops = LoopBuffer::draw(cam, &screen, &surface.depth, overlays);
    shade_and_downsample(cam, &surface, &loops)
}

/// The surface at every supersampled pixel: its nearest depth (`-inf` where it is absent) and
/// its interpolated normal there, which the shading and the loops' depth test read.
struct SurfaceBuffer {
    depth: Vec<f32>,
    normal: Vec<[f32; 3]>,
}

impl SurfaceBuffer {
    /// Rasterizes every triangle with a z-buffer; triangles with a corner off screen to
    /// infinity, or of no area on screen, are skipped.
    fn draw(
        cam: &Camera,
        screen: &[[f32; 3]],
        positions: &[V3],
        triangles: &[[u32; 3]],
        normals: &[[f32; 3]],
    ) -> SurfaceBuffer {
        let (w, h) = (cam.w, cam.h);
        let mut depth = vec![f32::NEG_INFINITY; w * h];
        let mut normal = vec![[0.0f32; 3]; w * h];
        for t in triangles {
            let [a, b, c] = t.map(|v| screen[v as usize]);
            if !(finite3(a) && finite3(b) && finite3(c)) {
                continue;
            }
            let area = edge(a, b, c);
            if area.abs() < 1e-12 {
                continue;
            }
            let x0 = a[0].min(b[0]).min(c[0]).floor().max(0.0) as usize;
            let y0 = a[1].min(b[1]).min(c[1]).floor().max(0.0) as usize;
            let x1 = (a[0].max(b[0]).max(c[0]).ceil().max(0.0) as usize).min(w);
            let y1 = (a[1].max(b[1]).max(c[1]).ceil().max(0.0) as usize).min(h);
            let [na, nb, nc] = corner_normals(t, positions, normals);
            let eps = -1e-4f32;
            for py in y0..y1 {
                for px in x0..x1 {
                    let p = [px as f32 + 0.5, py as f32 + 0.5, 0.0];
                    let wa = edge(b, c, p) / area;
                    let wb = edge(c, a, p) / area;
                    let wc = 1.0 - wa - wb;
                    if wa < eps || wb < eps || wc < eps {
                        continue;
                    }
                    let z = wa * a[2] + wb * b[2] + wc * c[2];
                    let i = py * w + px;
                    if z > depth[i] {
                        depth[i] = z;
                        normal[i] = [0, 1, 2].map(|k| wa * na[k] + wb * nb[k] + wc * nc[k]);
                    }
                }
            }
        }
        SurfaceBuffer { depth, normal }
    }
}

/// The normals to interpolate across triangle `t`: smooth shading, but flat across creases,
/// so a corner whose vertex normal is far from the face's normal (a box's edge) takes the
/// face's.
fn corner_normals(t: &[u32; 3], positions: &[V3], normals: &[[f32; 3]]) -> [[f32; 3]; 3] {
    let [pa, pb, pc] = t.map(|v| positions[v as usize]);
    let face = normalize(cross(sub(pb, pa), sub(pc, pa)));
    let face = [face[0] as f32, face[1] as f32, face[2] as f32];
    t.map(|v| {
        let n = normals[v as usize];
        if n[0] * face[0] + n[1] * face[1] + n[2] * face[2] > CREASE_COS {
            n
        } else {
            face
        }
    })
}

/// The loops at every supersampled pixel: the nearest fragment in front of the surface
/// (`visible`, drawn opaque) and behind it (`hidden`, drawn faint), so that a loop shows
/// where it runs round the back.
struct LoopBuffer {
    visible: Vec<Fragment>,
    hidden: Vec<Fragment>,
}

impl LoopBuffer {
    /// Draws every loop as capsules per edge, depth-tested against the surface's `depth`.
    fn draw(cam: &Camera, screen: &[[f32; 3]], depth: &[f32], overlays: &[Overlay]) -> LoopBuffer {
        let (w, h) = (cam.w, cam.h);
        let full_r = (0.0075 * w.min(h) as f32).max(2.0);
        let bias = 2.5 * (full_r * 1.35 + 1.5) / cam.scale as f32;
        let mut buf = LoopBuffer {
            visible: vec![Fragment::NONE; w * h],
            hidden: vec![Fragment::NONE; w * h],
        };
        for o in overlays {
            for c in o.cycles {
                let pen = Pen::of_cycle(screen, c, full_r, bias, o.family);
                for i in 0..c.len() {
                    let a = screen[c[i] as usize];
                    let b = screen[c[(i + 1) % c.len()] as usize];
                    if !(finite3(a) && finite3(b)) {
                        continue;
                    }
                    buf.capsule(cam, depth, a, b, &pen);
                }
            }
        }
        buf
    }

    /// Offers the pixels of the capsule round screen segment `a b` to the buffers: the core
    /// and rim where the segment is in front of the surface (within the pen's bias), a thinner
    /// core where it is behind.
    fn capsule(&mut self, cam: &Camera, depth: &[f32], a: [f32; 3], b: [f32; 3], pen: &Pen) {
        let (w, h) = (cam.w, cam.h);
        let Pen {
            core_r,
            rim_r,
            hidden_r,
            bias,
            family,
        } = *pen;
        let x0 = (a[0].min(b[0]) - rim_r).floor().max(0.0) as usize;
        let y0 = (a[1].min(b[1]) - rim_r).floor().max(0.0) as usize;
        let x1 = ((a[0].max(b[0]) + rim_r).ceil().max(0.0) as usize).min(w);
        let y1 = ((a[1].max(b[1]) + rim_r).ceil().max(0.0) as usize).min(h);
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        for py in y0..y1 {
            for px in x0..x1 {
                let p = [px as f32 + 0.5 - a[0], py as f32 + 0.5 - a[1]];
                let t = if len2 > 0.0 {
                    ((p[0] * d[0] + p[1] * d[1]) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let q = [p[0] - t * d[0], p[1] - t * d[1]];
                let dist = (q[0] * q[0] + q[1] * q[1]).sqrt();
                if dist > rim_r {
                    continue;
                }
                let z = a[2] + t * (b[2] - a[2]);
                let i = py * w + px;
                if z >= depth[i] - bias {
                    self.visible[i].offer(z, kind(family, dist > core_r));
                } else if dist <= hidden_r {
                    self.hidden[i].offer(z, kind(family, false));
                }
            }
        }
    }
}

/// How one loop is drawn: its capsules' widths in supersampled pixels, the depth slack that
/// keeps it in front of the surface it lies on, and its family's colour.
#[derive(Clone, Copy)]
struct Pen {
    core_r: f32,
    rim_r: f32,
    hidden_r: f32,
    bias: f32,
    family: Family,
}

impl Pen {
    /// A loop that is small on screen (an eyelet) is drawn thinner, down to 1.5 pixels wide,
    /// so that its shape shows rather than a blob; `full_r` is the core of a large one.
    fn of_cycle(screen: &[[f32; 3]], c: &[u32], full_r: f32, bias: f32, family: Family) -> Pen {
        let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
        for &v in c {
            let p = screen[v as usize];
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        let core_r = (0.12 * size).clamp(2.0, full_r);
        Pen {
            core_r,
            rim_r: core_r + (0.35 * core_r).max(1.0),
            hidden_r: 0.6 * core_r,
            bias,
            family,
        }
    }
}

/// Shades the surface, composites the loops over it, and averages `SS x SS` blocks into the
/// tile's RGB bytes: the supersampling is what smooths the edges of a CPU raster.
fn shade_and_downsample(cam: &Camera, surface: &SurfaceBuffer, loops: &LoopBuffer) -> Vec<u8> {
    let (w, h) = (cam.w, cam.h);
    let (depth, normal) = (&surface.depth, &surface.normal);
    let (visible, hidden) = (&loops.visible, &loops.hidden);
    let light = normalize(add(
        add(scale(cam.right, -0.45), scale(cam.up, 0.6)),
        scale(cam.toward, 0.75),
    ));
    let half = normalize(add(light, cam.toward));
    let to32 = |v: V3| [v[0] as f32, v[1] as f32, v[2] as f32];
    let (light, half, toward) = (to32(light), to32(half), to32(cam.toward));
    let bg = BACKGROUND.map(|x| x as f32 / 255.0);
    let pixel = |i: usize| -> [f32; 3] {
        let mut c = if depth[i] == f32::NEG_INFINITY {
            bg
        } else {
            let mut n = normal[i];
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if l > 0.0 {
                n = n.map(|x| x / l);
            }
            let dn = |n: [f32; 3], v: [f32; 3]| n[0] * v[0] + n[1] * v[1] + n[2] * v[2];
            if dn(n, toward) < 0.0 {
                n = n.map(|x| -x);
            }
            let diffuse = dn(n, light).max(0.0);
            let spec = dn(n, half).max(0.0).powi(40) * 0.25;
            let base = [0.78, 0.78, 0.80];
            base.map(|b| (b * (0.36 + 0.64 * diffuse) + spec).min(1.0))
        };
        if visible[i].kind != 0 {
            c = kind_color(visible[i].kind);
        } else if hidden[i].kind != 0 {
            let k = kind_color(hidden[i].kind);
            for j in 0..3 {
                c[j] += (k[j] - c[j]) * 0.45;
            }
        }
        c
    };
    let (tw, th) = (w / SS, h / SS);
    let mut out = Vec::with_capacity(tw * th * 3);
    for ty in 0..th {
        for tx in 0..tw {
            let mut sum = [0.0f32; 3];
            for sy in 0..SS {
                for sx in 0..SS {
                    let c = pixel((ty * SS + sy) * w + tx * SS + sx);
                    for j in 0..3 {
                        sum[j] += c[j];
                    }
                }
            }
            let n = (SS * SS) as f32;
            out.extend(sum.map(|s| (s / n * 255.0).round().clamp(0.0, 255.0) as u8));
        }
    }
    out
}

fn finite3(p: [f32; 3]) -> bool {
    p.iter().all(|c| c.is_finite())
}

/// Twice the signed area of `(a, b, p)` in the screen plane.
fn edge(a: [f32; 3], b: [f32; 3], p: [f32; 3]) -> f32 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_prefers_square_tiles() {
        assert_eq!(grid(1200, 400, 3), (3, 1, 400, 400));
        assert_eq!(grid(800, 800, 4), (2, 2, 400, 400));
        assert_eq!(grid(1000, 400, 1), (1, 1, 1000, 400));
        // 5 views in 900 x 600: 3 x 2 tiles of 300 x 300 beat 5 x 1 of 180 x 600.
        assert_eq!(grid(900, 600, 5), (3, 2, 300, 300));
    }

    #[test]
    fn cameras_are_orthonormal_and_right_handed() {
        for up in [Axis::X, Axis::Y, Axis::Z] {
            for el in [-90.0, 0.0, 30.0, 90.0] {
                let pts = [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]];
                let c = camera(&pts, up, el, 1, 3, [0.0; 3], 1.0, 100, 100);
                for (a, b) in [(c.right, c.up), (c.up, c.toward), (c.toward, c.right)] {
                    assert!(dot(a, b).abs() < 1e-12);
                }
                let z = cross(c.right, c.up);
                assert!(dot(z, c.toward) > 1.0 - 1e-12, "{up:?} {el}");
            }
        }
    }

    #[test]
    fn options_out_of_range_are_refused() {
        let ok = RenderOptions::default();
        assert!(ok.validate().is_ok());
        for bad in [
            RenderOptions {
                width: 0,
                ..ok.clone()
            },
            RenderOptions {
                height: 9000,
                ..ok.clone()
            },
            RenderOptions {
                views: 0,
                ..ok.clone()
            },
            RenderOptions {
                views: 17,
                ..ok.clone()
            },
            RenderOptions {
                width: 30,
                height: 30,
                views: 4,
                ..ok.clone()
            },
            RenderOptions {
                elevation: 91.0,
                ..ok.clone()
            },
            RenderOptions {
                elevation: f64::NAN,
                ..ok.clone()
            },
        ] {
            assert!(matches!(bad.validate(), Err(Error::Options(_))), "{bad:?}");
        }
    }
}
