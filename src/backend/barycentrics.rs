//! The barycentric family.

use super::check::{self, BaryCall};
use crate::{BaryQuery, BaryResult, Error, Interpolation, Triangle, Viewport};

/// Perspective-correct (or affine) barycentrics (see [`crate::barycentric`]).
pub trait Barycentrics {
    /// The barycentrics, checked.
    #[doc(hidden)]
    fn barycentric_core(&self, call: BaryCall<'_>) -> Result<Vec<BaryResult>, Error>;

    /// Barycentrics and interpolated uv for every query (see [`crate::barycentric`]).
    fn barycentric(
        &self,
        tris: &[Triangle],
        viewport: Viewport,
        queries: &[BaryQuery],
        interp: Interpolation,
    ) -> Result<Vec<BaryResult>, Error> {
        self.barycentric_core(check::barycentric(tris, viewport, queries, interp)?)
    }
}
