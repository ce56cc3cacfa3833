"""One backend shared by several Python threads: the lookups release the GIL and a GPU backend
queues them; every thread's result equals the one-thread result bit for bit."""

import threading

import numpy as np

import texsample as ts
from test_sample import gpu_or_skip, rng_texture, rng_uv


def shared_backend_in_threads(b, threads=4, rounds=5):
    t = b.texture2d(rng_texture(64, 64, 4))
    uvs = [rng_uv(50000, seed=20 + i) for i in range(threads)]
    want = [b.sample(t, uv) for uv in uvs]
    got = [[None] * rounds for _ in range(threads)]
    errors = []

    def work(i):
        try:
            for r in range(rounds):
                got[i][r] = b.sample(t, uvs[i])
        except Exception as e:  # surfaced below, not lost in the thread
            errors.append(e)

    ts_ = [threading.Thread(target=work, args=(i,)) for i in range(threads)]
    for th in ts_:
        th.start()
    for th in ts_:
        th.join()
    assert not errors, errors
    differ = sum(int((g.view(np.uint32) != want[i].view(np.uint32)).sum())
                 for i in range(threads) for g in got[i])
    print(f"{b.name}: {threads} threads x {rounds} lookups: {differ} floats differ from one thread's")
    assert differ == 0


def test_cpu_backend_shared_by_threads():
    shared_backend_in_threads(ts.backend("cpu"))


def test_gpu_backend_shared_by_threads():
    shared_backend_in_threads(gpu_or_skip())
