//! A plan applied: the texture stored once as the plan says, and lookups that run only what
//! the plan uses.

use super::{BackendKind, Plan, PlanSource};
use crate::{AnyBackend, AnyTexture2d, Cpu, Error, Format, Gpu, Lookup2d, Sampler, Texture2d};
use glam::{Vec2, Vec4};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// True when both coordinates of every query lie in [0, 1] (NaN does not).
pub(crate) fn all_inside(q: &[Vec2]) -> bool {
    let inside = |c: &[Vec2]| {
        c.iter()
            .all(|q| q.x >= 0.0 && q.x <= 1.0 && q.y >= 0.0 && q.y <= 1.0)
    };
    if q.len() < 1 << 16 {
        inside(q)
    } else {
        q.par_chunks(1 << 14).all(inside)
    }
}

/// A backend by reference, whichever kind.
#[derive(Clone, Copy)]
pub(super) enum BackendRef<'a> {
    Cpu(&'a Cpu),
    Gpu(&'a Gpu),
}

impl<'a> BackendRef<'a> {
    /// The backend of `kind` (the GPU's only when there is one: the planner makes GPU
    /// candidates only then).
    pub(super) fn new(kind: BackendKind, cpu: &'a Cpu, gpu: Option<&'a Gpu>) -> Self {
        match (kind, gpu) {
            (BackendKind::Gpu, Some(g)) => BackendRef::Gpu(g),
            _ => BackendRef::Cpu(cpu),
        }
    }

    pub(super) fn sample_into(
        &self,
        tex: &AnyTexture2d,
        s: &Sampler,
        q: &[Vec2],
        out: &mut [f32],
    ) -> Result<(), Error> {
        match (self, tex) {
            (BackendRef::Cpu(b), AnyTexture2d::Cpu(t)) => b.sample_2d_into(t, s, q, out),
            (BackendRef::Gpu(b), AnyTexture2d::Gpu(t)) => b.sample_2d_into(t, s, q, out),
            _ => Err(Error::WrongDevice),
        }
    }

    pub(super) fn sample(
        &self,
        tex: &AnyTexture2d,
        s: &Sampler,
        q: &[Vec2],
        channels: usize,
    ) -> Result<Vec<f32>, Error> {
        let mut out = vec![0.0; q.len() * channels];
        self.sample_into(tex, s, q, &mut out)?;
        Ok(out)
    }
}

/// A texture prepared by [`Plan::prepare`]: stored once at the plan's format and level on the
/// backend, with the plan's sampler.
pub struct PlannedTexture2d<'b> {
    backend: BackendRef<'b>,
    texture: AnyTexture2d,
    /// The sampler as planned (the user's wraps).
    sampler: Sampler,
    /// The sampler for calls whose queries all lie in [0, 1], when the plan says they do.
    inside: Option<Sampler>,
    channels: usize,
    fallbacks: AtomicU64,
}

impl Plan {
    /// Stores `texture` as the plan chose (its level `choice.level` of the box-filtered chain,
    /// in `choice.format`) on `backend`, which should be of the plan's `choice.backend` (any
    /// backend gives the same math; the plan's throughput was measured on that one).
    ///
    /// [`Error::BadPlan`] when `texture` is not of the size and format the plan was made for.
    pub fn prepare<'b>(
        &self,
        backend: &'b AnyBackend,
        texture: &Texture2d,
    ) -> Result<PlannedTexture2d<'b>, Error> {
        let got = PlanSource {
            width: texture.width(),
            height: texture.height(),
            format: texture.format(),
        };
        if got != self.source {
            return Err(Error::BadPlan(format!(
                "the plan is for a {}x{} {} texture, this one is {}x{} {}: plan again for it",
                self.source.width,
                self.source.height,
                self.source.format.name(),
                got.width,
                got.height,
                got.format.name()
            )));
        }
        let v = &self.choice;
        if v.format.channels() != texture.format().channels() {
            return Err(Error::BadPlan(format!(
                "the plan stores {} ({} channels) but the texture has {}: plan again for it",
                v.format.name(),
                v.format.channels(),
                texture.format().channels()
            )));
        }
        let stored = stored_texture(texture, v.format, v.level);
        let (backend, texture) = match backend {
            AnyBackend::Cpu(c) => (BackendRef::Cpu(c), AnyTexture2d::Cpu(stored)),
            AnyBackend::Gpu(g) => (BackendRef::Gpu(g), AnyTexture2d::Gpu(g.upload_2d(&stored)?)),
        };
        let sampler = self.sampler.sampler(v, false);
        sampler.validate()?;
        let inside = self.sampler.sampler(v, true);
        Ok(PlannedTexture2d {
            backend,
            texture,
            sampler,
            inside: (self.inside_unit && inside != sampler).then_some(inside),
            channels: v.format.channels(),
            fallbacks: AtomicU64::new(0),
        })
    }
}

/// Level `level` of `texture`'s box-filtered chain (built from its values at full precision),
/// stored in `format`.
pub(crate) fn stored_texture(texture: &Texture2d, format: Format, level: u32) -> Texture2d {
    if level == 0 {
        return texture.to_format(format);
    }
    let full = match texture.format().channels() {
        4 => texture.to_format(Format::Rgba32Float),
        _ => texture.to_format(Format::R32Float),
    };
    let chain = crate::cpu::mipmap2d::mip_chain_2d(&full);
    let levels = chain.levels();
    levels[(level as usize).min(levels.len() - 1)].to_format(format)
}

impl PlannedTexture2d<'_> {
    /// The stored texture (for [`Lookup2d::sample_2d_into`] and friends on the plan's
    /// backend, with [`PlannedTexture2d::sampler`]).
    pub fn texture(&self) -> &AnyTexture2d {
        &self.texture
    }

    /// The sampler as planned: the chosen filter and weight bits with the user's wraps,
    /// border, and matrix (none for an identity).
    pub fn sampler(&self) -> &Sampler {
        &self.sampler
    }

    /// Bytes the stored texture takes.
    pub fn texture_bytes(&self) -> u64 {
        match &self.texture {
            AnyTexture2d::Cpu(t) => t.as_bytes().len() as u64,
            AnyTexture2d::Gpu(t) => {
                let f = t.format();
                t.width() as u64 * t.height() as u64 * f.texel_bytes() as u64
            }
        }
    }

    /// Calls whose queries were not all in [0, 1] although the plan expected it, and so ran
    /// the wraps as given.
    pub fn fallbacks(&self) -> u64 {
        self.fallbacks.load(Ordering::Relaxed)
    }

    /// Samples every query into `out` (`queries.len() * channels` floats) as the plan chose.
    /// When the plan found every query in [0, 1], the queries are checked first and, all
    /// inside, mirror wraps run as clamp (the same bits); otherwise as given.
    pub fn sample_2d_into(&self, queries: &[Vec2], out: &mut [f32]) -> Result<(), Error> {
        let s = match &self.inside {
            Some(fast) if all_inside(queries) => fast,
            Some(_) => {
                self.fallbacks.fetch_add(1, Ordering::Relaxed);
                &self.sampler
            }
            None => &self.sampler,
        };
        self.backend.sample_into(&self.texture, s, queries, out)
    }

    /// [`PlannedTexture2d::sample_2d_into`], one `Vec4` a query (`(r, 0, 0, 1)` for one
    /// channel).
    pub fn sample_2d(&self, queries: &[Vec2]) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![0.0; queries.len() * self.channels];
        self.sample_2d_into(queries, &mut out)?;
        Ok(if self.channels == 4 {
            bytemuck::cast_slice(&out).to_vec()
        } else {
            out.iter().map(|&r| Vec4::new(r, 0.0, 0.0, 1.0)).collect()
        })
    }
}
