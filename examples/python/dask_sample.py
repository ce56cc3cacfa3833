"""Past one process: shard a query set with Dask, the texture sent once to each worker.

`dask.array.map_blocks` runs one lookup per chunk of an (N, 2) query array on a
`dask.distributed` cluster (a `LocalCluster` of 2 one-thread workers here; a real cluster the
same way). The texture goes to every worker once (`client.scatter(..., broadcast=True)`) and each
worker uploads it to its own backend once (cached on the worker, keyed by the scattered
texture), so a chunk costs its queries only; nothing else is shared between workers. The
sharded result is the single-process one bit for bit: every query's lookup reads only the
texture and the query.

Two measurements: queries held by the client (`map_blocks` over the array: each chunk's
queries go to a worker and its results come back, 24 bytes a query over loopback TCP), and
queries that live on the workers (each worker makes or loads its chunks itself and returns a
reduction: what a cluster over files or generated rays does), against one process of one
thread on the same chunks.

    python3 examples/python/dask_sample.py [--queries 4194304] [--chunk 524288] [--workers 2]
"""

import argparse
import time

import numpy as np

import texsample as ts


def _lookup(uv, texture, key, kwargs):
    """One chunk on a worker: its backend and texture made on first use, kept on the worker."""
    from distributed import get_worker

    w = get_worker()
    cache = getattr(w, "texsample_cache", None)
    if cache is None:
        cache = w.texsample_cache = {}
    if key not in cache:
        b = ts.backend("cpu", threads=1)
        cache[key] = (b, b.texture2d(texture))
    b, t = cache[key]
    return b.sample(t, np.ascontiguousarray(uv, dtype=np.float32), filter=kwargs["filter"],
                    wrap=kwargs["wrap"])


def broadcast(client, img):
    """The texture on every worker, once: a future that lookups name it by."""
    return client.scatter(img, broadcast=True)


def sample_sharded(tex, img, uv, *, chunk, filter="linear", wrap="repeat"):
    """`Backend.sample(texture2d(img), uv)` sharded over the workers holding `tex` (from
    `broadcast`), chunks of `chunk` queries; returns the (N, C) result gathered here."""
    import dask
    import dask.array as da
    from distributed import default_client

    # The queries go to the workers chunk by chunk (scattered, not embedded in the graph).
    parts = [uv[i:i + chunk] for i in range(0, len(uv), chunk)]
    futures = default_client().scatter(parts)
    q = da.concatenate([da.from_delayed(dask.delayed(f), p.shape, np.float32)
                        for f, p in zip(futures, parts)])
    c = img.shape[2] if img.ndim == 3 else 1
    out = q.map_blocks(_lookup, tex, tex.key, {"filter": filter, "wrap": wrap},
                       chunks=(q.chunks[0], (c,)), dtype=np.float32)
    return out.compute()


def chunk_queries(i, n):
    """Chunk i's queries, the same wherever they are made (seeded by the chunk)."""
    return np.random.default_rng([7, i]).random((n, 2), dtype=np.float32)


def _chunk_sum(i, n, texture, key):
    """Worker side: chunk i made here, looked up, reduced (per-channel f64 sums)."""
    out = _lookup(chunk_queries(i, n), texture, key, {"filter": "linear", "wrap": "repeat"})
    return out.astype(np.float64).sum(axis=0)


def sums_sharded(tex, chunks, n):
    """Per-chunk channel sums of chunks made on the workers holding `tex` (dask.delayed, one
    task a chunk)."""
    import dask

    tasks = [dask.delayed(_chunk_sum)(i, n, tex, tex.key) for i in range(chunks)]
    return np.stack(dask.compute(*tasks))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--queries", type=int, default=1 << 22)
    p.add_argument("--chunk", type=int, default=1 << 19)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--worker-chunks", type=int, default=32,
                   help="chunks made on the workers (their queries never travel)")
    p.add_argument("--repeat", type=int, default=5)
    a = p.parse_args()
    from dask.distributed import Client, LocalCluster

    rng = np.random.default_rng(1)
    img = rng.random((1024, 1024, 4), dtype=np.float32)
    uv = rng.random((a.queries, 2), dtype=np.float32)
    one = ts.backend("cpu", threads=1)
    t = one.texture2d(img)

    def median(f):
        times = []
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            r = f()
            times.append(time.perf_counter() - t0)
        return r, sorted(times)[len(times) // 2]

    k = a.worker_chunks

    def local_sums():
        return np.stack([one.sample(t, chunk_queries(i, a.chunk)).astype(np.float64).sum(axis=0)
                         for i in range(k)])

    want, t_one = median(lambda: one.sample(t, uv))
    want_sums, t_one_sums = median(local_sums)
    with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True) as cluster, \
            Client(cluster) as client:
        tex = broadcast(client, img)
        sums_sharded(tex, 2 * a.workers, 1024)  # warm: the texture uploaded on every worker
        got, t_dask = median(lambda: sample_sharded(tex, img, uv, chunk=a.chunk))
        got_sums, t_dask_sums = median(lambda: sums_sharded(tex, k, a.chunk))
    same = np.array_equal(got.view(np.uint32), want.view(np.uint32))
    same_sums = np.array_equal(got_sums.view(np.uint64), want_sums.view(np.uint64))
    mq, mq_w = a.queries / 1e6, k * a.chunk / 1e6
    print(f"bilinear lookups of a 1024x1024 rgba32float texture, chunks of {a.chunk} queries, "
          f"{a.workers} workers x 1 thread vs one process of 1 thread (median of {a.repeat}):")
    print(f"  {a.queries} queries from the client (map_blocks): {mq / t_dask:.1f} vs {mq / t_one:.1f} "
          f"Mq/s ({t_one / t_dask:.2f}x); same bits: {same}")
    print(f"  {k * a.chunk} queries made on the workers (delayed, sums back): {mq_w / t_dask_sums:.1f} "
          f"vs {mq_w / t_one_sums:.1f} Mq/s ({t_one_sums / t_dask_sums:.2f}x); same bits: {same_sums}")


if __name__ == "__main__":
    main()
