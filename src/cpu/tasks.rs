//! The CPU backend's parallel loops: one compiled loop per shape of work (element types), handed
//! the kernel's task as a `&dyn Fn`, called once per task of thousands of queries.
//!
//! Each kernel is compiled once per format x filter x wrap (x lanes) it can meet, as the GPU's
//! override constants; its parallel loop is not. Written inline, rayon's machinery
//! (`bridge_producer_consumer`, `join_context`, `StackJob`) was compiled once per kernel
//! instantiation: about 4,000 copies and half the library's LLVM IR (`cargo llvm-lines`). Here it
//! is compiled once per element type pair, and the only cost is one indirect call per task.

use rayon::prelude::*;

/// Runs `task(o, i)` on the matching chunks of `out` (`out_per_task` items each) and `input`
/// (`in_per_task` each), in parallel; as many tasks as the shorter of the two has chunks.
pub(crate) fn zip_tasks<O: Send, I: Sync>(
    out: &mut [O],
    out_per_task: usize,
    input: &[I],
    in_per_task: usize,
    task: &(dyn Fn(&mut [O], &[I]) + Sync),
) {
    out.par_chunks_mut(out_per_task.max(1))
        .zip(input.par_chunks(in_per_task.max(1)))
        .for_each(|(o, i)| task(o, i));
}

/// Runs `task(k, o)` on every chunk `o` of `out` (`per_task` items each; chunk `k` starts at item
/// `k * per_task`), in parallel.
pub(crate) fn indexed_tasks<O: Send>(
    out: &mut [O],
    per_task: usize,
    task: &(dyn Fn(usize, &mut [O]) + Sync),
) {
    out.par_chunks_mut(per_task.max(1))
        .enumerate()
        .for_each(|(k, o)| task(k, o));
}
