//! The CPU twin of `kernels/cube_prefilter.wgsl`: one level of a prefiltered environment, the
//! same sums in the same order, destination texels in parallel; and the chain.

use super::texel::LoadTexel;
use crate::kernels::cube_prefilter::CubePrefilter;
use crate::kernels::mipmap2d::level_count;
use crate::{MipChainCube, Texture2d, TextureCube};
use glam::{Vec3, Vec4};
use rayon::prelude::*;

/// As `pow_int` in the WGSL.
#[inline(always)]
pub(crate) fn pow_int(c: f32, p: u32) -> f32 {
    let (mut r, mut b, mut e) = (1.0f32, c, p);
    while e != 0 {
        if e & 1 != 0 {
            r *= b;
        }
        e >>= 1;
        if e != 0 {
            b *= b;
        }
    }
    r
}

/// One destination texel's sums, as `main` in the WGSL: (weighted RGBA, weight).
fn sums<T: LoadTexel>(faces: &[T; 6], d: &CubePrefilter, j: usize) -> (Vec4, f32) {
    let t = d.dst[j];
    let dir = Vec3::new(t[0], t[1], t[2]);
    let n = d.uniforms.src_size as usize;
    let (mut acc, mut wsum) = (Vec4::ZERO, 0.0f32);
    for (f, face) in faces.iter().enumerate() {
        for y in 0..n {
            for x in 0..n {
                let l = d.src[(f * n + y) * n + x];
                let c = dir.x * l[0] + dir.y * l[1] + dir.z * l[2];
                if c > d.uniforms.cos_cut {
                    let w = pow_int(c, d.uniforms.power) * l[3];
                    acc += face.load_texel(x as i32, y as i32) * w;
                    wsum += w;
                }
            }
        }
    }
    (acc, wsum)
}

/// The level's texels from the sums: weighted sum / weight sum, per destination texel.
pub(crate) fn finish(s: &[(Vec4, f32)]) -> Vec<Vec4> {
    s.iter().map(|(a, w)| *a / *w).collect()
}

/// Every destination texel's sums (face by face, rows top to bottom).
fn level_sums(base: &TextureCube, d: &CubePrefilter) -> Vec<(Vec4, f32)> {
    let faces = base.faces_raw();
    let n = base.size() as usize;
    macro_rules! typed {
        ($variant:ident) => {{
            let f = std::array::from_fn(|i| match &faces[i].texels {
                crate::texture::Texels::$variant(t) => super::texel::$variant(t, n),
                _ => unreachable!("TextureCube faces share one format"),
            });
            (0..d.dst.len())
                .into_par_iter()
                .map(|j| sums(&f, d, j))
                .collect()
        }};
    }
    match &faces[0].texels {
        crate::texture::Texels::Rgba8(_) => typed!(Rgba8),
        crate::texture::Texels::Srgba8(_) => typed!(Srgba8),
        crate::texture::Texels::Rgba32F(_) => typed!(Rgba32F),
        crate::texture::Texels::R32F(_) => typed!(R32F),
        crate::texture::Texels::R8(_) => typed!(R8),
        crate::texture::Texels::Rgba16F(_) => typed!(Rgba16F),
    }
}

/// A cube level of side `m` in `format` from RGBA values face by face.
pub(crate) fn cube_level(format: crate::Format, m: u32, v: &[Vec4]) -> TextureCube {
    let per = (m * m) as usize;
    let faces =
        std::array::from_fn(|f| Texture2d::from_filtered(format, m, m, &v[f * per..(f + 1) * per]));
    TextureCube::from_faces(faces).expect("six square faces of one size and format")
}

/// The prefiltered chain of `base`: level 0 the base, level k the lobe of roughness
/// k / (levels - 1) (`kernels::cube_prefilter`).
pub(crate) fn prefilter_cube(base: &TextureCube) -> MipChainCube {
    let n = base.size();
    let levels = level_count(n, n);
    let mut out = vec![base.clone()];
    for k in 1..levels {
        let d = CubePrefilter::new(base.format(), n, k, levels);
        let v = finish(&level_sums(base, &d));
        out.push(cube_level(base.format(), d.uniforms.dst_size as u32, &v));
    }
    MipChainCube::from_built(out)
}
