//! Perspective-correct barycentrics for points in screen space, and the uv they interpolate.
//!
//! A triangle's vertices come in clip space (`Vec4`, as a vertex shader writes them) with a uv
//! each; a query is a pixel position and a triangle index. Clip space maps to pixels as WebGPU
//! does: `px = (x/w + 1)/2 * W`, `py = (1 - y/w)/2 * H` (framebuffer y points down).
//!
//! Formulation: edge functions in screen space give the screen-linear weights
//! `l_i = E_i(p) / A` (`E_0 = edge(s1, s2, p)` and so on; `A = edge(s0, s1, s2)`). The affine
//! variant returns `l`; the perspective-correct one interpolates `l_i / w_i` and divides by its
//! sum (the lecture's ratio of two functions linear in screen space).
//!
//! ```
//! use glam::{Vec2, Vec4};
//! use texsample::prelude::*;
//! use texsample::{BaryQuery, BaryStatus, Cpu, Interpolation, Vertex, Viewport};
//! // A triangle covering the lower left of a 100x100 viewport, its vertices at w = 1, 2, 4.
//! let v = |x: f32, y: f32, w: f32, uv: Vec2| Vertex { clip: Vec4::new(x * w, y * w, 0.0, w), uv };
//! let tri = [v(-1.0, -1.0, 1.0, Vec2::ZERO), v(1.0, -1.0, 2.0, Vec2::X), v(-1.0, 1.0, 4.0, Vec2::Y)];
//! let vp = Viewport { width: 100.0, height: 100.0 };
//! let q = [(25.0, 75.0), (70.0, 50.0), (90.0, 10.0)].map(|(x, y)| BaryQuery { p: Vec2::new(x, y), tri: 0 });
//! let r = Cpu::new().barycentric(&[tri], vp, &q, Interpolation::Perspective)?;
//! assert_eq!(r[0].status, BaryStatus::Inside);
//! assert_eq!(r[1].status, BaryStatus::Outside); // extrapolated weights
//! assert_eq!(r[2].status, BaryStatus::Behind); // the triangle's plane there is behind the eye
//! // Screen-space weights are (1/2, 1/4, 1/4); weighted by 1/w: (1/2, 1/8, 1/16), normalized.
//! assert!((r[0].b - glam::Vec3::new(8.0, 2.0, 1.0) / 11.0).abs().max_element() < 1e-6);
//! # Ok::<(), texsample::Error>(())
//! ```
//!
//! # The trade: how wrong is affine?
//! Along a span whose ends have clip w values `w0` and `w1 = rho * w0`, a point at screen
//! parameter `s` has the perspective-correct parameter `t(s) = s / (rho - (rho - 1) s)`. The
//! affine error `e(s) = s - t(s)` has `e'(s) = 1 - rho / D^2` with `D = rho - (rho - 1) s`, zero at
//! `D = sqrt(rho)`, that is at `s* = sqrt(rho) / (sqrt(rho) + 1)`, where
//! `e(s*) = s* (1 - 1/sqrt(rho)) = (sqrt(rho) - 1) / (sqrt(rho) + 1)`.
//! So the affine parameter is off by at most `(sqrt(rho) - 1) / (sqrt(rho) + 1)` of the span's
//! coordinate range: 0.25% at rho = 1.01, 2.4% at 1.1, 17% at 2, 52% at 10, 82% at 100; zero for a
//! parallel projection (rho = 1). `tests/all/barycentric.rs` measures it against this bound.
//!
//! # Results that are not a plain inside hit
//! Every query gets a [`BaryStatus`]; anything but `Inside` and `Outside` comes with zero
//! barycentrics and uv, never NaN.

use glam::{Vec2, Vec3, Vec4};

/// One vertex: clip-space position and texture coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    /// Clip-space position (x, y, z, w).
    pub clip: Vec4,
    /// Texture coordinate.
    pub uv: Vec2,
}

/// Three vertices.
pub type Triangle = [Vertex; 3];

/// The framebuffer size in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewport {
    /// Width in pixels.
    pub width: f32,
    /// Height in pixels.
    pub height: f32,
}

/// A pixel position and the triangle to interpolate there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaryQuery {
    /// Pixel position (x right, y down).
    pub p: Vec2,
    /// Index into the triangle slice.
    pub tri: u32,
}

/// Perspective-correct or screen-linear interpolation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Interpolation {
    /// Interpolate `a / w` and `1 / w` linearly and divide (what rasterizers do).
    #[default]
    Perspective,
    /// Interpolate `a` linearly in screen space: exact only for a parallel projection.
    Affine,
}

/// Why a result is what it is. Keep in sync with the `BARY_*` constants in
/// `kernels/barycentric.wgsl`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum BaryStatus {
    /// The point is inside the triangle or on an edge (all screen-space weights >= 0).
    Inside = 0,
    /// The point is outside: the weights are extrapolated (finite, some negative).
    Outside = 1,
    /// The triangle has zero area in screen space (or the weights overflowed): zeros returned.
    Degenerate = 2,
    /// A vertex has w <= 0 (behind the eye, not clipped), or the triangle's plane at this pixel is
    /// at or behind the eye (perspective only): zeros returned.
    Behind = 3,
    /// A NaN or infinite coordinate in the query or a vertex: zeros returned.
    NonFinite = 4,
    /// The triangle index is out of range: zeros returned.
    NoTriangle = 5,
}

impl BaryStatus {
    /// From the kernel's code.
    pub fn from_code(c: u32) -> BaryStatus {
        match c {
            0 => BaryStatus::Inside,
            1 => BaryStatus::Outside,
            2 => BaryStatus::Degenerate,
            3 => BaryStatus::Behind,
            4 => BaryStatus::NonFinite,
            _ => BaryStatus::NoTriangle,
        }
    }
}

/// One query's answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaryResult {
    /// Barycentric weights of vertices 0, 1, 2 (summing to 1 for valid results).
    pub b: Vec3,
    /// The interpolated uv.
    pub uv: Vec2,
    /// Why.
    pub status: BaryStatus,
}

impl BaryResult {
    /// True for a point inside the triangle (or on an edge).
    pub fn valid(&self) -> bool {
        self.status == BaryStatus::Inside
    }
}
