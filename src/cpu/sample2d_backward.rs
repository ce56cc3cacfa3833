//! The CPU twin of `kernels/sample2d_backward.wgsl`: the backward pass of the 2D lookup, the
//! same steps in the same order. The GPU adds each tap's fixed-point integer with two u32
//! atomics; here it is an i64 `wrapping_add`, into one accumulator per thread (small textures)
//! or one shared array of `AtomicI64` (large ones): the same integers, so the same bits.

use super::common::*;
use super::sample2d::Params;
use super::texel::{with_loader, LoadTexel};
use crate::kernels::sample2d_backward::{to_fixed, Sample2dBackward};
use crate::{Grad2d, Texture2d};
use glam::{Vec2, Vec4};
use rayon::prelude::*;
use std::sync::atomic::{AtomicI64, Ordering};

/// Accumulators of at most this many bytes are kept once per thread (no contention: all queries
/// on one texel cost what spread queries cost); above it, one shared array of atomics.
pub(crate) const PRIVATE_BYTES: usize = 64 << 20;

/// Where the taps' integers go.
trait Sink {
    fn add(&mut self, slot: usize, v: i64);
    /// A hint that `slot` is added to soon.
    #[inline(always)]
    fn prefetch(&self, _slot: usize) {}
}

impl Sink for [i64] {
    #[inline(always)]
    fn add(&mut self, slot: usize, v: i64) {
        self[slot] = self[slot].wrapping_add(v);
    }
    #[inline(always)]
    fn prefetch(&self, slot: usize) {
        #[cfg(target_arch = "x86_64")]
        if let Some(v) = self.get(slot) {
            // SAFETY: SSE is part of x86_64; a prefetch never faults.
            unsafe {
                use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
                _mm_prefetch::<_MM_HINT_T0>((v as *const i64).cast());
            }
        }
    }
}

/// Adds held back and their cache lines prefetched, so that the misses of many queries' taps
/// overlap (an accumulator the size of the texture, 8 bytes a channel, outgrows the cache: one
/// add at a time waits for each miss). The same adds, later: the same integer sums.
struct Batch<'s, S: Sink + ?Sized> {
    inner: &'s mut S,
    buf: [(usize, i64); BATCH],
    len: usize,
}

const BATCH: usize = 128;

impl<'s, S: Sink + ?Sized> Batch<'s, S> {
    fn new(inner: &'s mut S) -> Self {
        Batch {
            inner,
            buf: [(0, 0); BATCH],
            len: 0,
        }
    }

    #[inline(always)]
    fn flush(&mut self) {
        for &(slot, v) in &self.buf[..self.len] {
            self.inner.add(slot, v);
        }
        self.len = 0;
    }
}

impl<S: Sink + ?Sized> Sink for Batch<'_, S> {
    #[inline(always)]
    fn add(&mut self, slot: usize, v: i64) {
        if self.len == BATCH {
            self.flush();
        }
        self.inner.prefetch(slot);
        self.buf[self.len] = (slot, v);
        self.len += 1;
    }
}

struct Shared<'a>(&'a [AtomicI64]);

impl Sink for Shared<'_> {
    #[inline(always)]
    fn add(&mut self, slot: usize, v: i64) {
        // Wraps on overflow, as the GPU's words do; the order of the adds does not matter.
        self.0[slot].fetch_add(v, Ordering::Relaxed);
    }
}

/// The uniforms the backward pass adds to the lookup's.
#[derive(Clone, Copy)]
struct Bw {
    shift: i32,
    /// The border color's first slot.
    border_slot: usize,
    channels: usize,
    width: usize,
    coords: bool,
}

/// `fixed_add` of the WGSL: p's integer added to `slot` (zero products add nothing).
#[inline(always)]
fn fixed_add(sink: &mut (impl Sink + ?Sized), slot: usize, p: f32, shift: i32) {
    if (p.to_bits() & 0x7f800000) == 0 {
        return;
    }
    let v = to_fixed(p, shift);
    if v != 0 {
        sink.add(slot, v);
    }
}

#[inline(always)]
fn tap(b: &Bw, sink: &mut (impl Sink + ?Sized), x: i32, y: i32, w: f32, g: Vec4) {
    if w == 0.0 {
        // Every product would be zero and add nothing.
        return;
    }
    let slot = if x >= 0 && y >= 0 {
        (y as usize * b.width + x as usize) * b.channels
    } else {
        b.border_slot
    };
    if b.channels == 4 {
        let g = g.to_array();
        for (c, g) in g.iter().enumerate() {
            fixed_add(sink, slot + c, flush_subnormal(w * g), b.shift);
        }
    } else {
        fixed_add(sink, slot, flush_subnormal(w * g.x), b.shift);
    }
}

#[inline(always)]
fn texel_or_border(p: &Params, t: &impl LoadTexel, x: i32, y: i32) -> Vec4 {
    if x < 0 || y < 0 {
        return p.border;
    }
    t.load_texel(x, y)
}

/// `gdot` of the WGSL: sum_c g_c d_c in channel order, no fused multiply-add.
#[inline(always)]
fn gdot(channels: usize, g: Vec4, d: Vec4) -> f32 {
    if channels == 1 {
        return g.x * d.x;
    }
    ((g.x * d.x + g.y * d.y) + g.z * d.z) + g.w * d.w
}

/// One query, as `backward` in the WGSL: its taps into `sink`, its coordinate gradient back.
#[inline(always)]
fn backward<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    b: &Bw,
    t: &impl LoadTexel,
    sink: &mut (impl Sink + ?Sized),
    q_in: Vec2,
    g: Vec4,
) -> Vec2 {
    let mut q = Vec2::new(flush_subnormal(q_in.x), flush_subnormal(q_in.y));
    if is_nonfinite(q.x) || is_nonfinite(q.y) {
        tap(b, sink, -1, -1, 1.0, g);
        return Vec2::ZERO;
    }
    if p.use_matrix {
        q = apply_matrix(p.m[0], p.m[1], p.m[2], q);
        q = Vec2::new(flush_subnormal(q.x), flush_subnormal(q.y));
        if is_nonfinite(q.x) || is_nonfinite(q.y) {
            tap(b, sink, -1, -1, 1.0, g);
            return Vec2::ZERO;
        }
    }
    if FILTER == FILTER_NEAREST {
        let x = axis_nearest(q.x, p.size[0], WRAP_U);
        let y = axis_nearest(q.y, p.size[1], WRAP_V);
        tap(b, sink, x, y, 1.0, g);
        return Vec2::ZERO;
    }
    let ax = axis_linear(q.x, p.size[0], WRAP_U, p.weight_bits);
    let ay = axis_linear(q.y, p.size[1], WRAP_V, p.weight_bits);
    let (a, bb) = (ax.w, ay.w);
    tap(b, sink, ax.i0, ay.i0, (1.0 - a) * (1.0 - bb), g);
    tap(b, sink, ax.i0, ay.i1, (1.0 - a) * bb, g);
    tap(b, sink, ax.i1, ay.i0, a * (1.0 - bb), g);
    tap(b, sink, ax.i1, ay.i1, a * bb, g);
    if !b.coords {
        return Vec2::ZERO;
    }
    let c00 = texel_or_border(p, t, ax.i0, ay.i0);
    let c10 = texel_or_border(p, t, ax.i1, ay.i0);
    let c01 = texel_or_border(p, t, ax.i0, ay.i1);
    let c11 = texel_or_border(p, t, ax.i1, ay.i1);
    let dx = (c10 - c00) * (1.0 - bb) + (c11 - c01) * bb;
    let dy = (c01 - c00) * (1.0 - a) + (c11 - c10) * a;
    let su = gdot(b.channels, g, dx) * p.size[0] as f32;
    let sv = gdot(b.channels, g, dy) * p.size[1] as f32;
    if p.use_matrix {
        let (m0, m1) = (p.m[0], p.m[1]);
        return Vec2::new(m0.x * su + m0.y * sv, m1.x * su + m1.y * sv);
    }
    Vec2::new(su, sv)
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

/// One run of queries into one sink; coordinate gradients into `dq` (empty: not wanted).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn part<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32>(
    p: &Params,
    b: &Bw,
    t: &impl LoadTexel,
    sink: &mut (impl Sink + ?Sized),
    queries: &[Vec2],
    grads: &[f32],
    dq: &mut [Vec2],
) {
    let mut batch = Batch::new(sink);
    for (i, q) in queries.iter().enumerate() {
        let g = grad_of(grads, b.channels, i);
        let d = backward::<FILTER, WRAP_U, WRAP_V>(p, b, t, &mut batch, *q, g);
        if let Some(o) = dq.get_mut(i) {
            *o = d;
        }
    }
    batch.flush();
}

/// Queries per task on the shared-atomics path.
const TASK: usize = 4096;

/// The whole pass for one compiled (filter, wraps): the integer sums, one per slot.
#[allow(clippy::too_many_arguments)]
fn run<const FILTER: u32, const WRAP_U: u32, const WRAP_V: u32, T: LoadTexel>(
    p: &Params,
    b: &Bw,
    t: &T,
    slots: usize,
    queries: &[Vec2],
    grads: &[f32],
    dq: &mut [Vec2],
    private_bytes: usize,
) -> Vec<Vec<i64>> {
    let ch = b.channels;
    let threads = rayon::current_num_threads().max(1);
    let n = queries.len();
    if private_bytes > 0 && (slots * 8 * threads <= private_bytes || n <= TASK) {
        // One accumulator per part, parts in a fixed split; summed by the caller (integers: any
        // order gives the same bits).
        let parts = if n <= TASK { 1 } else { threads };
        let len = n.div_ceil(parts).max(1);
        let dq_len = if dq.is_empty() { 0 } else { len };
        let mut dq_parts: Vec<&mut [Vec2]> = if dq.is_empty() {
            (0..n.div_ceil(len))
                .map(|_| <&mut [Vec2]>::default())
                .collect()
        } else {
            dq.chunks_mut(dq_len).collect()
        };
        let sums: Vec<Vec<i64>> = queries
            .par_chunks(len)
            .zip(grads.par_chunks(len * ch))
            .zip(dq_parts.par_iter_mut())
            .map(|((q, g), d)| {
                let mut acc = vec![0i64; slots];
                part::<FILTER, WRAP_U, WRAP_V>(p, b, t, acc.as_mut_slice(), q, g, d);
                acc
            })
            .collect();
        return sums;
    }
    let shared: Vec<AtomicI64> = (0..slots).map(|_| AtomicI64::new(0)).collect();
    let dq_len = if dq.is_empty() { 0 } else { TASK };
    let work = queries.par_chunks(TASK).zip(grads.par_chunks(TASK * ch));
    if dq_len == 0 {
        work.for_each(|(q, g)| {
            part::<FILTER, WRAP_U, WRAP_V>(p, b, t, &mut Shared(&shared), q, g, &mut [])
        });
    } else {
        work.zip(dq.par_chunks_mut(dq_len)).for_each(|((q, g), d)| {
            part::<FILTER, WRAP_U, WRAP_V>(p, b, t, &mut Shared(&shared), q, g, d)
        });
    }
    vec![shared.into_iter().map(AtomicI64::into_inner).collect()]
}

/// Picks the compiled loop for the sampler's filter and wrap modes.
#[allow(clippy::too_many_arguments)]
fn dispatch<T: LoadTexel>(
    p: &Params,
    b: &Bw,
    t: &T,
    slots: usize,
    q: &[Vec2],
    g: &[f32],
    dq: &mut [Vec2],
    private: usize,
) -> Vec<Vec<i64>> {
    macro_rules! wrap_v {
        ($f:ident, $u:ident) => {
            match p.wrap_v {
                WRAP_REPEAT => run::<$f, $u, WRAP_REPEAT, T>(p, b, t, slots, q, g, dq, private),
                WRAP_MIRROR => run::<$f, $u, WRAP_MIRROR, T>(p, b, t, slots, q, g, dq, private),
                WRAP_CLAMP => run::<$f, $u, WRAP_CLAMP, T>(p, b, t, slots, q, g, dq, private),
                _ => run::<$f, $u, WRAP_BORDER, T>(p, b, t, slots, q, g, dq, private),
            }
        };
    }
    macro_rules! wrap_u {
        ($f:ident) => {
            match p.wrap_u {
                WRAP_REPEAT => wrap_v!($f, WRAP_REPEAT),
                WRAP_MIRROR => wrap_v!($f, WRAP_MIRROR),
                WRAP_CLAMP => wrap_v!($f, WRAP_CLAMP),
                _ => wrap_v!($f, WRAP_BORDER),
            }
        };
    }
    if p.filter == FILTER_NEAREST {
        wrap_u!(FILTER_NEAREST)
    } else {
        wrap_u!(FILTER_LINEAR)
    }
}

/// The backward pass of `d.lookup` over `queries` with upstream gradients `grads` (checked by
/// the caller: `queries.len() * channels` finite floats). `private_bytes`: the largest
/// per-thread accumulators (above it, shared atomics).
pub(crate) fn backward_2d(
    tex: &Texture2d,
    d: &Sample2dBackward,
    queries: &[Vec2],
    grads: &[f32],
    private_bytes: usize,
) -> Grad2d {
    let channels = tex.format().channels();
    let p = Params::new(&d.lookup);
    let b = Bw {
        shift: d.uniforms.shift,
        border_slot: d.uniforms.slots as usize,
        channels,
        width: tex.width() as usize,
        coords: d.key.coords,
    };
    let mut dq = if d.key.coords {
        vec![Vec2::ZERO; queries.len()]
    } else {
        Vec::new()
    };
    let w = tex.width() as usize;
    let sums = with_loader!(&tex.texels, w, |t| {
        dispatch(&p, &b, t, d.slots(), queries, grads, &mut dq, private_bytes)
    });
    Grad2d::from_parts(&sums, d.slots(), channels, d.uniforms.shift, dq)
}
