//! A plan applied: the texture stored once as the plan says, and lookups that run only what
//! the plan uses.

use super::kinds::sealed::Kind;
use super::{Plan, PlanSampler, Plannable, Variant};
use crate::AnyBackendRef;
use crate::PlanProblem;
use crate::{AnyBackend, Error, Format, Texture2d};
use glam::Vec4;
use std::sync::atomic::{AtomicU64, Ordering};

/// A texture prepared by [`Plan::prepare`]: stored once at the plan's format and level on the
/// backend, read with the plan's filter, weight bits and seamless flag.
pub struct PlannedTexture<'b, T: Plannable> {
    backend: AnyBackendRef<'b>,
    texture: T::Any,
    sampler: PlanSampler,
    variant: Variant,
    /// The plan found every query in [0, 1] and a mirror wrap: check each call's queries and
    /// run mirror as clamp when they all are.
    inside: bool,
    channels: usize,
    bytes: u64,
    fallbacks: AtomicU64,
}

/// A planned 2D texture.
pub type PlannedTexture2d<'b> = PlannedTexture<'b, Texture2d>;

impl Plan {
    /// Stores `texture` as the plan chose (its level `choice.level` of the box-filtered chain,
    /// in `choice.format`) on `backend`, which should be of the plan's `choice.backend` (any
    /// backend gives the same math; the plan's throughput was measured on that one).
    ///
    /// [`Error::BadPlan`] when `texture` is not of the kind, size and format the plan was made
    /// for.
    pub fn prepare<'b, T: Plannable>(
        &self,
        backend: &'b AnyBackend,
        texture: &T,
    ) -> Result<PlannedTexture<'b, T>, Error> {
        let stored = self.store(texture)?;
        let backend = backend.by_ref();
        Ok(PlannedTexture {
            backend,
            bytes: stored.bytes(),
            channels: stored.out_channels(),
            texture: T::upload(backend, &stored)?,
            sampler: self.sampler.clone(),
            variant: self.choice,
            inside: self.inside_unit && self.sampler.inside_changes(),
            fallbacks: AtomicU64::new(0),
        })
    }

    /// `texture` as the plan stores it (level `choice.level` of its box-filtered chain, in
    /// `choice.format`), for a caller that uploads it and holds its backend itself (the Python
    /// module); [`Plan::prepare`] is this and the upload. [`Error::BadPlan`] when `texture` is
    /// not of the kind, size and format the plan was made for.
    ///
    /// ```
    /// # use texsample::prelude::*;
    /// # use texsample::{Cpu, Filter, Metric, Planner, Sampler, Texture2d, Wrap};
    /// let tex = Texture2d::from_r32f(4, 4, &[0.5; 16])?;
    /// let q: Vec<glam::Vec2> = (0..256).map(|i| glam::Vec2::splat(i as f32 / 256.0)).collect();
    /// let plan = Planner::new(&tex, Sampler::new(Filter::Linear, Wrap::Mirror))
    ///     .with_calibration_ms(2)
    ///     .plan(&q, 1e-3, Metric::Max)?;
    /// let stored = plan.store(&tex)?;
    /// assert_eq!(stored.format(), plan.choice.format);
    /// let out = Cpu::new().sample_2d(&stored, &plan.sampler_2d(&q), &q)?;
    /// assert!((out[7].x - 0.5).abs() <= 1e-3);
    /// # Ok::<(), texsample::Error>(())
    /// ```
    pub fn store<T: Plannable>(&self, texture: &T) -> Result<T, Error> {
        let got = texture.source();
        if got != self.source {
            let words = |s: &super::PlanSource| {
                format!(
                    "{:?} {}x{}x{} {}",
                    s.kind,
                    s.width,
                    s.height,
                    s.depth,
                    s.format.name()
                )
            };
            return Err(Error::BadPlan(PlanProblem::Texture {
                plan: words(&self.source),
                given: words(&got),
            }));
        }
        let v = self.choice;
        if v.format.channels() != got.format.channels() {
            return Err(Error::BadPlan(PlanProblem::Channels {
                format: v.format,
                given: got.format.channels(),
            }));
        }
        Ok(texture
            .levels(v.level)
            .pop()
            .expect("level 0 at least")
            .to_format(v.format))
    }

    /// The sampler a 2D plan's lookup of `queries` runs: the chosen filter and weight bits, the
    /// user's wraps, border and matrix; mirror as clamp (the same bits) where the plan found
    /// every query in [0, 1] and these are too ([`PlannedTexture::sample_into`] does the same).
    pub fn sampler_2d(&self, queries: &[glam::Vec2]) -> crate::Sampler {
        let inside =
            self.inside_unit && self.sampler.inside_changes() && Texture2d::inside(queries);
        self.sampler.sampler_2d(&self.choice, inside)
    }
}

/// Level `level` of `texture`'s box-filtered chain (built from its values at full precision),
/// stored in `format` (level 0: the texture itself, converted).
pub(crate) fn stored_texture(texture: &Texture2d, format: Format, level: u32) -> Texture2d {
    if level == 0 {
        return texture.to_format(format);
    }
    texture
        .levels(level)
        .pop()
        .expect("level 0 at least")
        .to_format(format)
}

impl<T: Plannable> PlannedTexture<'_, T> {
    /// The stored texture, on the plan's backend.
    pub fn texture(&self) -> &T::Any {
        &self.texture
    }

    /// The variant it runs.
    pub fn variant(&self) -> &Variant {
        &self.variant
    }

    /// Bytes the stored texture takes.
    pub fn texture_bytes(&self) -> u64 {
        self.bytes
    }

    /// Floats a result has (4, or 1 for one-channel 2D textures).
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Calls whose queries were not all in [0, 1] although the plan expected it, and so ran
    /// the wraps as given.
    pub fn fallbacks(&self) -> u64 {
        self.fallbacks.load(Ordering::Relaxed)
    }

    /// Samples every query into `out` ([`PlannedTexture::channels`] floats a query) as the
    /// plan chose. When the plan found every query in [0, 1], the queries are checked first
    /// and, all inside, mirror wraps run as clamp (the same bits); otherwise as given.
    pub fn sample_into(&self, queries: &[T::Query], out: &mut [f32]) -> Result<(), Error> {
        let inside = self.inside && T::inside(queries);
        if self.inside && !inside {
            self.fallbacks.fetch_add(1, Ordering::Relaxed);
        }
        if out.len() != queries.len() * self.channels {
            return Err(Error::OutputLength {
                expected: queries.len() * self.channels,
                got: out.len(),
            });
        }
        T::sample_into(
            self.backend,
            &self.texture,
            &self.sampler,
            &self.variant,
            inside,
            queries,
            out,
        )
    }

    /// [`PlannedTexture::sample_into`], one `Vec4` a query (`(r, 0, 0, 1)` for one channel).
    pub fn sample(&self, queries: &[T::Query]) -> Result<Vec<Vec4>, Error> {
        let mut out = vec![0.0; queries.len() * self.channels];
        self.sample_into(queries, &mut out)?;
        Ok(if self.channels == 4 {
            bytemuck::cast_slice(&out).to_vec()
        } else {
            out.iter().map(|&r| Vec4::new(r, 0.0, 0.0, 1.0)).collect()
        })
    }
}
