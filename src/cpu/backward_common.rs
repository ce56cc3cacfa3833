//! The CPU twin of `kernels/backward_common.wgsl`: what the backward passes share. The GPU adds
//! each tap's fixed-point integer with two u32 atomics; here it is an i64 `wrapping_add`, into
//! one accumulator per thread (small textures) or one shared array of `AtomicI64` (large ones):
//! the same integers, so the same bits. Adds are held back in batches with their cache lines
//! prefetched, so that the misses of many queries overlap (an accumulator of 8 bytes a texel
//! channel outgrows the cache; one add at a time waits for each miss).

use super::common::flush_subnormal;
use crate::kernels::backward_common::to_fixed;
use glam::Vec4;
use rayon::prelude::*;
use std::sync::atomic::{AtomicI64, Ordering};

/// Accumulators of at most this many bytes are kept once per thread (no contention: all queries
/// on one texel cost what spread queries cost); above it, one shared array of atomics.
pub(crate) const PRIVATE_BYTES: usize = 64 << 20;

/// Adds held back at most.
const BATCH: usize = 128;

/// Queries per task on the shared-atomics path.
const TASK: usize = 4096;

enum Target<'a> {
    Private(&'a mut [i64]),
    Shared(&'a [AtomicI64]),
}

/// One thread's view of the accumulator, with its batch of held-back adds.
pub(crate) struct Acc<'a> {
    target: Target<'a>,
    /// The accumulator's first slot (for prefetching: never dereferenced through this).
    base: *const i64,
    buf: [(usize, i64); BATCH],
    len: usize,
    /// The border color's first slot.
    border_slot: usize,
    /// Texel channels: 1 or 4.
    pub channels: usize,
    shift: i32,
}

impl Acc<'_> {
    fn flush(&mut self) {
        let buf = &self.buf[..self.len];
        match &mut self.target {
            Target::Private(a) => {
                for &(slot, v) in buf {
                    a[slot] = a[slot].wrapping_add(v);
                }
            }
            Target::Shared(a) => {
                for &(slot, v) in buf {
                    // Wraps on overflow, as the GPU's words do.
                    a[slot].fetch_add(v, Ordering::Relaxed);
                }
            }
        }
        self.len = 0;
    }

    #[inline(always)]
    fn add(&mut self, slot: usize, v: i64) {
        if self.len == BATCH {
            self.flush();
        }
        #[cfg(target_arch = "x86_64")]
        // SAFETY: SSE is part of x86_64; a prefetch never faults, whatever the address (the
        // shared atomics' base is their own array: a hint there too). Never dereferenced.
        unsafe {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            _mm_prefetch::<_MM_HINT_T0>(self.base.wrapping_add(slot).cast());
        }
        self.buf[self.len] = (slot, v);
        self.len += 1;
    }

    /// `fixed_add` of the WGSL: p's integer added to `slot` (zero products add nothing).
    #[inline(always)]
    fn fixed_add(&mut self, slot: usize, p: f32) {
        let v = to_fixed(p, self.shift);
        if v != 0 {
            self.add(slot, v);
        }
    }

    /// One tap: weight `w` of texel `texel` (its index in the texture), or of the border color
    /// (`None`), times the upstream gradient `g`, into every channel.
    #[inline(always)]
    pub fn tap(&mut self, texel: Option<usize>, w: f32, g: Vec4) {
        if w == 0.0 {
            // Every product would be zero and add nothing.
            return;
        }
        let slot = texel.map_or(self.border_slot, |t| t * self.channels);
        if self.channels == 4 {
            for (c, g) in g.to_array().iter().enumerate() {
                self.fixed_add(slot + c, flush_subnormal(w * g));
            }
        } else {
            self.fixed_add(slot, flush_subnormal(w * g.x));
        }
    }
}

/// `gdot` of the WGSL: sum_c g_c d_c in channel order, no fused multiply-add.
#[inline(always)]
pub(crate) fn gdot(channels: usize, g: Vec4, d: Vec4) -> f32 {
    if channels == 1 {
        return g.x * d.x;
    }
    ((g.x * d.x + g.y * d.y) + g.z * d.z) + g.w * d.w
}

/// Upstream gradient `i` as RGBA (one-channel: (g, 0, 0, 0)), as `grad_of` in the WGSL.
#[inline(always)]
fn grad_of(grads: &[f32], channels: usize, i: usize) -> Vec4 {
    if channels == 1 {
        Vec4::new(grads[i], 0.0, 0.0, 0.0)
    } else {
        Vec4::from_slice(&grads[4 * i..4 * i + 4])
    }
}

/// What a backward pass is accumulated into: `slots` integers (texel channels, then the border
/// color's `channels`), the fixed point's `shift`, and at most `private_bytes` of per-thread
/// accumulators in all (above it, or 0, one shared array of atomics).
#[derive(Clone, Copy)]
pub(crate) struct Layout {
    pub slots: usize,
    pub channels: usize,
    pub shift: i32,
    pub private_bytes: usize,
}

/// Runs `per_query(acc, query, g)` over every query (its result into `dq[i]` when `dq` is not
/// empty) and returns the integer sums, in parts (one per thread) to be added by the caller.
pub(crate) fn accumulate<Q: Copy + Sync, D: Send>(
    l: Layout,
    queries: &[Q],
    grads: &[f32],
    dq: &mut [D],
    per_query: impl Fn(&mut Acc<'_>, Q, Vec4) -> D + Sync,
) -> Vec<Vec<i64>> {
    let ch = l.channels;
    let run = |target: Target<'_>, q: &[Q], g: &[f32], d: &mut [D]| {
        let base = match &target {
            Target::Private(a) => a.as_ptr(),
            Target::Shared(a) => a.as_ptr().cast(),
        };
        let mut acc = Acc {
            target,
            base,
            buf: [(0, 0); BATCH],
            len: 0,
            border_slot: l.slots - ch,
            channels: ch,
            shift: l.shift,
        };
        for (i, q) in q.iter().enumerate() {
            let r = per_query(&mut acc, *q, grad_of(g, ch, i));
            if let Some(o) = d.get_mut(i) {
                *o = r;
            }
        }
        acc.flush();
    };
    spread(l, queries, grads, dq, &run)
}

/// The task's loop over one run of queries, as `accumulate` builds it.
type Run<'r, Q, D> = dyn Fn(Target<'_>, &[Q], &[f32], &mut [D]) + Sync + 'r;

/// `accumulate`'s parallel part: the parts and their accumulators. Compiled once per query and
/// result type, not once per backward kernel instantiation (`tasks.rs` says why).
fn spread<Q: Sync, D: Send>(
    l: Layout,
    queries: &[Q],
    grads: &[f32],
    dq: &mut [D],
    run: &Run<'_, Q, D>,
) -> Vec<Vec<i64>> {
    let ch = l.channels;
    let n = queries.len();
    let threads = rayon::current_num_threads().max(1);
    if l.private_bytes > 0 && (l.slots * 8 * threads <= l.private_bytes || n <= TASK) {
        // One accumulator per part, parts in a fixed split.
        let parts = if n <= TASK { 1 } else { threads };
        let len = n.div_ceil(parts).max(1);
        let mut dq_parts: Vec<&mut [D]> = if dq.is_empty() {
            (0..n.div_ceil(len))
                .map(|_| <&mut [D]>::default())
                .collect()
        } else {
            dq.chunks_mut(len).collect()
        };
        return queries
            .par_chunks(len)
            .zip(grads.par_chunks(len * ch))
            .zip(dq_parts.par_iter_mut())
            .map(|((q, g), d)| {
                let mut a = vec![0i64; l.slots];
                run(Target::Private(&mut a), q, g, d);
                a
            })
            .collect();
    }
    let shared: Vec<AtomicI64> = (0..l.slots).map(|_| AtomicI64::new(0)).collect();
    let work = queries.par_chunks(TASK).zip(grads.par_chunks(TASK * ch));
    if dq.is_empty() {
        work.for_each(|(q, g)| run(Target::Shared(&shared), q, g, &mut []));
    } else {
        work.zip(dq.par_chunks_mut(TASK))
            .for_each(|((q, g), d)| run(Target::Shared(&shared), q, g, d));
    }
    vec![shared.into_iter().map(AtomicI64::into_inner).collect()]
}
