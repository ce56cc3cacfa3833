"""texsample.torch: autograd functions on texsample's deterministic backward passes.

gradcheck in float64 (computed in float32: the tolerance says why), the same lookup and texel
gradient as torch's own grid_sample (an independent peer), the texel gradient the same bits
over repeated backward calls, and a 200-step Adam fit that ends at the same texture bit for bit
on the CPU and the GPU. `.ci/run` installs torch and sets TEXSAMPLE_REQUIRE_EXTRAS=1, under
which a missing torch fails these tests instead of skipping them; alone:
`pip install torch && python3 -m pytest -q python/tests/test_torch.py`."""

import os

import numpy as np
import pytest

try:
    import torch
except ImportError as e:  # pragma: no cover - depends on the machine
    if os.environ.get("TEXSAMPLE_REQUIRE_EXTRAS") == "1":
        raise RuntimeError("TEXSAMPLE_REQUIRE_EXTRAS=1 but torch is not installed") from e
    pytest.skip(f"torch is not installed: {e}", allow_module_level=True)

import texsample as ts
import texsample.torch  # noqa: F401  (ts.torch)
from test_sample import gpu_or_skip


def away_from_kinks(n, size, rng):
    """Coordinates whose x = u * size - 0.5 has its fraction in [0.2, 0.8]: bilinear is smooth
    within 0.2 / size of them, so central differences of step 1e-3 see no kink."""
    i = rng.integers(0, size - 1, n)
    return (i + 0.5 + rng.uniform(0.2, 0.8, n)) / size


def test_gradcheck_2d():
    # Inputs float64, computed in float32: the outputs carry f32 rounding (~3e-8 on values
    # ~0.5), which central differences of step eps = 1e-3 magnify to ~3e-5; atol 2e-4 covers
    # that, and the fixed-point texel gradient's grid (2^-shift, far below it).
    rng = np.random.default_rng(1)
    tex = torch.tensor(rng.random((5, 6, 4)), dtype=torch.float64, requires_grad=True)
    uv = np.stack([away_from_kinks(12, 6, rng), away_from_kinks(12, 5, rng)], -1)
    uv = torch.tensor(uv, dtype=torch.float64, requires_grad=True)
    for wrap in ("repeat", "clamp"):
        f = lambda t, q: ts.torch.sample(t, q, wrap=wrap)  # noqa: E731
        assert torch.autograd.gradcheck(f, (tex, uv), eps=1e-3, atol=2e-4, rtol=1e-3)
    print("gradcheck 2D (texels and uv, repeat and clamp): passed at eps 1e-3, atol 2e-4")


def test_gradcheck_cube():
    # Directions through face +Z (|x|, |y| < 1 = z), their face coordinates away from texel
    # centers as above; the same tolerance.
    rng = np.random.default_rng(2)
    s = 4
    faces = torch.tensor(rng.random((6, s, s, 4)), dtype=torch.float64, requires_grad=True)
    fs, ft = away_from_kinks(10, s, rng), away_from_kinks(10, s, rng)
    d = np.stack([2 * fs - 1, -(2 * ft - 1), np.ones(10)], -1) * rng.uniform(0.5, 2, (10, 1))
    dirs = torch.tensor(d, dtype=torch.float64, requires_grad=True)
    f = lambda t, q: ts.torch.sample_cube(t, q)  # noqa: E731
    assert torch.autograd.gradcheck(f, (faces, dirs), eps=1e-3, atol=2e-4, rtol=1e-3)
    print("gradcheck cube (faces and directions): passed at eps 1e-3, atol 2e-4")


def test_same_as_grid_sample():
    # torch.nn.functional.grid_sample, bilinear, align_corners=False, padding "border" is our
    # linear + clamp (x = u W - 0.5, grid = 2u - 1). Forward and texel gradient in float64 on
    # torch's side; ours in float32 with 24 weight bits. Values: 1e-6 (f32 rounding of a blend
    # of four values in [0, 1]). Texel gradients: a texel sums ~100 taps here (up to 40 in
    # size); our taps are rounded to the fixed point's grid and the sum to f32, so 1e-6 of the
    # largest |gradient|, in relative terms.
    rng = np.random.default_rng(3)
    h, w, n = 12, 16, 4000
    img = rng.random((h, w, 4)).astype(np.float32)
    uv = rng.uniform(-0.2, 1.2, (n, 2)).astype(np.float32)
    g = rng.standard_normal((n, 4)).astype(np.float32)
    tex = torch.tensor(img, requires_grad=True)
    ours = ts.torch.sample(tex, torch.tensor(uv), wrap="clamp")
    (ours * torch.tensor(g)).sum().backward()
    t64 = torch.tensor(img, dtype=torch.float64).permute(2, 0, 1)[None].requires_grad_()
    grid = torch.tensor(2 * uv - 1, dtype=torch.float64)[None, None]
    theirs = torch.nn.functional.grid_sample(t64, grid, mode="bilinear", padding_mode="border",
                                             align_corners=False)[0, :, 0].T
    (theirs * torch.tensor(g, dtype=torch.float64)).sum().backward()
    dv = (ours.double() - theirs).abs().max().item()
    want = t64.grad[0].permute(1, 2, 0)
    dg = ((tex.grad.double() - want).abs().max() / want.abs().max()).item()
    print(f"vs grid_sample (f64): values differ by <= {dv:.2e}, texel gradients by <= {dg:.2e} "
          f"of the largest ({want.abs().max().item():.1f})")
    assert dv <= 1e-6 and dg <= 1e-6


def test_texel_gradient_is_the_same_bits_every_time():
    # Many queries a texel (200,000 on 16 x 16): where atomics in another order would round
    # differently, a fixed-point sum does not.
    rng = np.random.default_rng(4)
    tex = torch.tensor(rng.random((16, 16, 4), dtype=np.float32), requires_grad=True)
    uv = torch.tensor(rng.random((200_000, 2), dtype=np.float32), requires_grad=True)
    g = torch.tensor(rng.standard_normal((200_000, 4)).astype(np.float32))
    backends = [ts.backend("cpu"), ts.backend("cpu", threads=1), gpu_or_skip()]
    first = None
    for b in backends:
        for _ in range(3):
            tex.grad = uv.grad = None
            (ts.torch.sample(tex, uv, backend=b) * g).sum().backward()
            bits = (tex.grad.numpy().view(np.uint32).copy(), uv.grad.numpy().view(np.uint32).copy())
            first = first or bits
            assert np.array_equal(bits[0], first[0]) and np.array_equal(bits[1], first[1])
    print(f"texel and uv gradients: the same bits over 3 calls on each of {len(backends)} backends")


def fit(backend, steps=200):
    rng = np.random.default_rng(5)
    y, x = np.mgrid[0:64, 0:64] / 64.0
    truth = np.stack([np.sin(6 * x), np.cos(5 * y), x * y, np.ones_like(x)], -1).astype(np.float32)
    uv = rng.random((16384, 2), dtype=np.float32)
    target = torch.tensor(ts.backend("cpu").sample(ts.backend("cpu").texture2d(truth), uv))
    uv = torch.tensor(uv)
    tex = torch.zeros(64, 64, 4, requires_grad=True)
    opt = torch.optim.Adam([tex], lr=0.05)
    for _ in range(steps):
        opt.zero_grad()
        loss = ((ts.torch.sample(tex, uv, backend=backend) - target) ** 2).mean()
        loss.backward()
        opt.step()
    return tex.detach().numpy(), float(loss.detach()), truth


def test_adam_fit_is_the_same_texture_on_cpu_and_gpu():
    torch.manual_seed(0)
    a, loss_a, truth = fit(ts.backend("cpu"))
    b, loss_b, _ = fit(gpu_or_skip())
    n = int((a.view(np.uint32) != b.view(np.uint32)).sum())
    print(f"Adam, 200 steps, 64x64x4 from 16384 lookups: loss {loss_a:.3e} (cpu) {loss_b:.3e} (gpu), "
          f"{n} of {a.size} texel floats differ")
    assert n == 0 and loss_a < 1e-3


def test_fixed_texture_and_devices():
    b = ts.backend("cpu")
    img = np.random.default_rng(6).random((8, 8, 4), dtype=np.float32)
    t = b.texture2d(img)
    uv = torch.rand(50, 2, requires_grad=True)
    v = ts.torch.sample(t, uv, backend=b)
    v.sum().backward()
    ref = torch.rand(50, 2, requires_grad=True)
    with torch.no_grad():
        ref.copy_(uv)
    ts.torch.sample(torch.tensor(img), ref, backend=b).sum().backward()
    assert torch.equal(uv.grad, ref.grad)  # a texsample Texture2d: the same uv gradient
    with pytest.raises(TypeError, match="torch.Tensor or a texsample Texture2d"):
        ts.torch.sample(img, uv)
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        ts.torch.sample(torch.tensor(img), torch.rand(5, 3))
