//! The host code of `kernels/mipmap3d.wgsl`: 3D mip chains built on the GPU, level by level.

use super::Gpu;
use crate::kernels::mipmap3d::{level_count_3d, Mipmap3d};
use crate::{Error, MipChain3d, Texture3d};

impl Gpu {
    /// The mip chain of `base` down to 1x1x1, each level made on the GPU from the one above
    /// (`kernels/mipmap3d.wgsl`) and stored in the base's format: the same bits as
    /// [`MipChains::mip_chain_3d`](crate::MipChains::mip_chain_3d). Each level is read back to the host and
    /// uploaded as the source of the next.
    pub(crate) fn gpu_mip_chain_3d(&self, base: &Texture3d) -> Result<MipChain3d, Error> {
        let mut levels = vec![base.clone()];
        for _ in 1..level_count_3d([base.width(), base.height(), base.depth()]) {
            let src = levels.last().expect("the base is there");
            let d = Mipmap3d::new(src.format(), [src.width(), src.height(), src.depth()]);
            let gt = self.upload_texture_3d(src)?;
            let dst = d.dst_size();
            let n = dst.iter().map(|&s| s as usize).product();
            let v = self.mip_level(d.key, bytemuck::bytes_of(&d.uniforms), &gt.view, &d.taps, n)?;
            levels.push(Texture3d::from_filtered(src.format(), dst, &v));
        }
        Ok(MipChain3d::from_built(levels))
    }
}
