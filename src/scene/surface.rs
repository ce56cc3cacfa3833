//! What the shapes and meshes hand the renderer: the local surface at a hit, and the camera's
//! clip space (for the barycentric kernel).

use crate::Viewport;
use glam::{DMat3, DVec2, DVec3};

/// The shape's local surface at a hit: normal (unit), uv, the uv parametrization's tangents
/// `dp/du`, `dp/dv`, and the unit normal's derivative along the surface `dn/dp` (object space).
#[derive(Clone, Copy, Debug)]
pub(super) struct LocalHit {
    pub t: f64,
    pub normal: DVec3,
    pub uv: DVec2,
    pub dpdu: DVec3,
    pub dpdv: DVec3,
    pub dndp: DMat3,
    /// The mesh triangle hit (meshes only).
    pub tri: Option<u32>,
}

/// World to clip space for the barycentric kernel: the scene camera's pinhole as a projection
/// whose `x/w, y/w` are the normalized device coordinates of the pixel the ray went through
/// (`px = (x/w + 1)/2 W`, `py = (1 - y/w)/2 H`, [`crate::barycentric`]'s convention) and
/// whose `w` is the depth along the view axis.
pub(super) struct ClipSpace {
    pub eye: DVec3,
    pub f: DVec3,
    pub r: DVec3,
    pub u: DVec3,
    /// `tan(fov / 2)`, and that times the aspect ratio.
    pub ty: f64,
    pub tx: f64,
    pub viewport: Viewport,
}

impl ClipSpace {
    pub(super) fn clip(&self, world: DVec3) -> DVec3 {
        let e = world - self.eye;
        DVec3::new(
            e.dot(self.r) / self.tx,
            e.dot(self.u) / self.ty,
            e.dot(self.f),
        )
    }
}
