"""Does a texsample lookup release the GIL? Two Python threads, each with its own 1-thread CPU
backend, sample 2^22 bilinear queries at once; against the same work done one after the other
in one thread. Ratio ~2 on 2 free cores = the lookups ran in parallel (~1 = serialized by the
GIL). Median of 5, warm. Run: python3 benches/peers/python_gil.py (after pip install ./python).
"""

import platform
import statistics
import threading
import time

import numpy as np

import texsample as ts

N = 1 << 22
rng = np.random.default_rng(1)
img = rng.random((1024, 1024, 4), dtype=np.float32)
uv = rng.random((N, 2), dtype=np.float32)
backends = [ts.backend("cpu", threads=1) for _ in range(2)]
textures = [b.texture2d(img) for b in backends]
outs = [np.empty((N, 4), np.float32) for _ in range(2)]


def work(i):
    backends[i].sample(textures[i], uv, out=outs[i])


def serial():
    work(0)
    work(1)


def threaded():
    ts_ = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in ts_:
        t.start()
    for t in ts_:
        t.join()


def median(f, k=5):
    f()
    times = []
    for _ in range(k):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


s, t = median(serial), median(threaded)
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
print(f"CPU: {cpu}; 2 x 2^22 bilinear rgba32float 1024^2 random queries, 1-thread backends")
print(f"one thread, one after the other: {s * 1e3:.1f} ms ({2 * N / s / 1e6:.1f} Mq/s)")
print(f"two Python threads at once:      {t * 1e3:.1f} ms ({2 * N / t / 1e6:.1f} Mq/s)")
print(f"speed-up {s / t:.2f}x (2 = the GIL is released during the lookups)")
