//! Lookups by footprint: a 2D texture read by queries with screen derivatives, the candidates
//! mip-mapped (nearest mip, trilinear, anisotropic), the truth the footprint's box integral.

use super::bounds::Stats;
use super::kinds::{mode, sealed};
use super::{PlanSampler, PlanSource, Plannable, TextureKind, Variant};
use crate::prelude::*;
use crate::{Error, Filter, Format, Sampler, Texture2d};
use glam::DVec4;
use rayon::prelude::*;

/// A 2D texture looked up by footprint: queries are [`GradQuery`] (uv and its screen
/// derivatives), candidates add mip-mapped lookups (nearest mip, trilinear, anisotropic 4 and 16
/// taps) to the plain ones (the stored base only), and the truth is the footprint's box
/// integral: the mean of the f64 bilinear lookup of the full-precision texture over a k x k
/// grid of the pixel's parallelogram `uv + a dx + b dy`, `a, b` in (-1/2, 1/2), k = 2 samples a
/// texel of the footprint's longer side, 1 to 32. No candidate has a closed-form bound (their
/// error is the filter's). Cheap to make (the texels are shared).
#[derive(Clone, Debug)]
pub struct Minified2d(pub Texture2d);

impl Plannable for Minified2d {}

const MIP_MODES: &[Variant] = &[
    mode(Filter::Nearest, 24, false, None, 1),
    mode(Filter::Linear, 24, false, None, 1),
    mode(Filter::Linear, 24, false, Some(Filter::Nearest), 1),
    mode(Filter::Linear, 24, false, Some(Filter::Linear), 1),
    mode(Filter::Linear, 8, false, Some(Filter::Linear), 1),
    mode(Filter::Linear, 24, false, Some(Filter::Linear), 4),
    mode(Filter::Linear, 24, false, Some(Filter::Linear), 16),
];

impl PlanSampler {
    /// The mip sampler of `v`: no mips reads level 0 only (max lod 0).
    pub(crate) fn mip_sampler(&self, v: &Variant) -> crate::MipSampler {
        let ms = crate::MipSampler::new(self.sampler_2d(v, false))
            .with_mip_filter(v.mip_filter.unwrap_or(Filter::Nearest))
            .with_max_aniso(v.max_aniso);
        if v.mip_filter.is_none() {
            ms.with_lod_range(0.0, 0.0)
        } else {
            ms
        }
    }
}

impl sealed::Kind for Minified2d {
    type Query = crate::GradQuery;
    type UserSampler = Sampler;
    type Any = crate::AnyMipTexture2d;

    fn source(&self) -> PlanSource {
        PlanSource {
            kind: TextureKind::Minified2d,
            ..self.0.source()
        }
    }

    fn plan_sampler(s: &Sampler) -> Result<PlanSampler, Error> {
        <Texture2d as sealed::Kind>::plan_sampler(s)
    }

    fn levels(&self, max_level: u32) -> Vec<Self> {
        self.0
            .levels(max_level)
            .into_iter()
            .map(Minified2d)
            .collect()
    }

    fn to_format(&self, f: Format) -> Self {
        Minified2d(self.0.to_format(f))
    }

    fn bytes(&self) -> u64 {
        // The chain a mip-mapped variant stores: about 4/3 of the base.
        crate::cpu::mipmap2d::mip_chain_2d(&self.0).bytes() as u64
    }

    fn modes() -> &'static [Variant] {
        MIP_MODES
    }

    fn out_channels(&self) -> usize {
        self.0.format().channels()
    }

    fn truth(&self, s: &PlanSampler, q: &[crate::GradQuery]) -> Vec<DVec4> {
        let truth = s.sampler_2d(&Variant::truth(self.0.format()), false);
        let n = self.0.width().max(self.0.height()) as f64;
        q.par_iter()
            .map(|g| {
                let Some(uv) = crate::reference::matrix_2d(&truth, g.uv) else {
                    return truth.border.as_dvec4();
                };
                let (dx, dy) = (g.dx.as_dvec2(), g.dy.as_dvec2());
                if !(dx.is_finite() && dy.is_finite()) {
                    return crate::reference::sample_2d_uv(&self.0, &truth, uv);
                }
                // Derivatives through the matrix's linear part, as the lookup does.
                let m = truth.matrix.map(|m| m.as_dmat3());
                let lin = |d: glam::DVec2| match m {
                    Some(m) => glam::DVec2::new(
                        m.x_axis.x * d.x + m.y_axis.x * d.y,
                        m.x_axis.y * d.x + m.y_axis.y * d.y,
                    ),
                    None => d,
                };
                let (dx, dy) = (lin(dx), lin(dy));
                let long = dx.length().max(dy.length()) * n;
                let k = (2.0 * long).ceil().clamp(1.0, 32.0) as u32;
                let mut acc = DVec4::ZERO;
                for j in 0..k {
                    for i in 0..k {
                        let a = (i as f64 + 0.5) / k as f64 - 0.5;
                        let b = (j as f64 + 0.5) / k as f64 - 0.5;
                        acc +=
                            crate::reference::sample_2d_uv(&self.0, &truth, uv + dx * a + dy * b);
                    }
                }
                acc / (k * k) as f64
            })
            .collect()
    }

    fn inside(_: &[crate::GradQuery]) -> bool {
        false
    }

    fn upload(b: crate::AnyBackendRef<'_>, t: &Self) -> Result<crate::AnyMipTexture2d, Error> {
        b.upload_mip_2d(&b.mip_chain_2d(&t.0)?)
    }

    fn sample_into(
        b: crate::AnyBackendRef<'_>,
        t: &crate::AnyMipTexture2d,
        s: &PlanSampler,
        v: &Variant,
        _: bool,
        q: &[crate::GradQuery],
        out: &mut [f32],
    ) -> Result<(), Error> {
        let ms = s.mip_sampler(v);
        let q = crate::MipQueries::Grad(q);
        b.sample_2d_mip_into(t, &ms, q, out)
    }

    fn stats(&self, _: &PlanSampler) -> Stats {
        Stats::none()
    }

    fn storage_error(&self, stored: &Self) -> f64 {
        self.0.storage_error(&stored.0)
    }
}
