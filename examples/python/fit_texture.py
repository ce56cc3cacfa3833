"""Fit a 64x64 texture to observations of it: bilinear lookups at random uv, Adam on the texels.

With torch installed, `ts.torch.sample` is the autograd function (its backward pass is
texsample's deterministic one); without torch, the same loop in numpy with `Backend.backward`
and a hand-written Adam. Either way the fitted texture is the same bits on the CPU and the GPU.

    python3 examples/python/fit_texture.py [--backend cpu|gpu] [--steps 200] [--numpy]
"""

import argparse
import time

import numpy as np

import texsample as ts


def truth(n=64):
    y, x = np.mgrid[0:n, 0:n] / n
    return np.stack([np.sin(6 * x), np.cos(5 * y), x * y, np.ones_like(x)], -1).astype(np.float32)


def fit_torch(b, uv, target, steps, lr):
    import torch
    import texsample.torch  # noqa: F401

    tex = torch.zeros(64, 64, 4, requires_grad=True)
    opt = torch.optim.Adam([tex], lr=lr)
    uv, target = torch.from_numpy(uv), torch.from_numpy(target)
    for _ in range(steps):
        opt.zero_grad()
        loss = ((ts.torch.sample(tex, uv, backend=b) - target) ** 2).mean()
        loss.backward()
        opt.step()
    return tex.detach().numpy(), float(loss.detach())


def fit_numpy(b, uv, target, steps, lr, betas=(0.9, 0.999), eps=1e-8):
    tex = np.zeros((64, 64, 4), np.float32)
    m, v = np.zeros_like(tex), np.zeros_like(tex)
    for step in range(1, steps + 1):
        out = b.sample(b.texture2d(tex), uv)
        diff = out - target
        loss = float((diff.astype(np.float64) ** 2).mean())
        g = b.backward(b.texture2d(tex), uv, (2 / diff.size) * diff)
        m = betas[0] * m + (1 - betas[0]) * g
        v = betas[1] * v + (1 - betas[1]) * g * g
        mh, vh = m / (1 - betas[0] ** step), v / (1 - betas[1] ** step)
        tex = (tex - lr * mh / (np.sqrt(vh) + eps)).astype(np.float32)
    return tex, loss


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--backend", default="cpu")
    p.add_argument("--steps", type=int, default=200)
    p.add_argument("--observations", type=int, default=16384)
    p.add_argument("--numpy", action="store_true", help="the numpy loop even if torch is installed")
    a = p.parse_args()
    b = ts.backend(a.backend)
    rng = np.random.default_rng(5)
    uv = rng.random((a.observations, 2), dtype=np.float32)
    t = truth()
    target = b.sample(b.texture2d(t), uv)
    use_torch = not a.numpy
    if use_torch:
        try:
            import torch  # noqa: F401
        except ImportError:
            use_torch = False
    t0 = time.perf_counter()
    tex, loss = (fit_torch if use_torch else fit_numpy)(b, uv, target, a.steps, 0.05)
    secs = time.perf_counter() - t0
    print(f"{'torch' if use_torch else 'numpy'} Adam on {b.describe()}: {a.steps} steps in {secs:.2f} s, "
          f"final loss {loss:.3e}, largest texel error {float(np.abs(tex - t).max()):.3e}")


if __name__ == "__main__":
    main()
