"""1D and 3D lookups from Python: against an f64 numpy reference, the CLI (the Rust library)
bit for bit, and the GPU bit for bit; the 3D backward pass repeat-identical and GPU = CPU."""

import pathlib
import tempfile

import numpy as np
import pytest

import texsample as ts
from test_sample import gpu_or_skip, run_cli, wrap_index


def trilinear_f64(vol, q, wrap):
    d, h, w, _ = vol.shape
    pos = [q[:, i].astype(np.float64) * n - 0.5 for i, n in enumerate((w, h, d))]
    base = [np.floor(p).astype(np.int64) for p in pos]
    frac = [(p - np.floor(p))[:, None] for p, in zip(pos)]
    vol = vol.astype(np.float64)
    acc = 0.0
    for dz in (0, 1):
        for dy in (0, 1):
            for dx in (0, 1):
                wgt = 1.0
                for f, o in zip(frac, (dx, dy, dz)):
                    wgt = wgt * (f if o else 1 - f)
                x = wrap_index(base[0] + dx, w, wrap)
                y = wrap_index(base[1] + dy, h, wrap)
                z = wrap_index(base[2] + dz, d, wrap)
                acc = acc + vol[z, y, x] * wgt
    return acc


@pytest.mark.parametrize("wrap", ["repeat", "clamp"])
def test_trilinear_matches_f64_reference(wrap):
    # Tolerance 3e-7: values in [0, 1], 24-bit weights, eight f32 products summed (one more
    # level of rounding than bilinear's 2e-7).
    rng = np.random.default_rng(4)
    vol = rng.random((9, 11, 13, 4), dtype=np.float32)
    q = rng.uniform(-1, 2, (20000, 3)).astype(np.float32)
    b = ts.backend("cpu")
    got = b.sample(b.texture3d(vol), q, wrap=wrap)
    err = np.abs(got - trilinear_f64(vol, q, wrap)).max()
    print(f"trilinear {wrap}: largest |texsample - f64| = {err:.3e}")
    assert got.shape == (20000, 4)
    assert err <= 3e-7


@pytest.mark.parametrize("kind", ["1d", "3d"])
def test_bit_for_bit_with_the_rust_library(kind):
    rng = np.random.default_rng(6)
    if kind == "3d":
        tex = rng.random((5, 6, 7, 4), dtype=np.float32)
        q = rng.uniform(-1, 2, (4000, 3)).astype(np.float32)
    else:
        tex = rng.random((33, 4), dtype=np.float32)
        q = rng.uniform(-1, 2, (4000, 1)).astype(np.float32)
    q[0] = np.nan
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        np.save(d / "t.npy", tex)
        np.save(d / "q.npy", q)
        run_cli("sample", "--texture", str(d / "t.npy"), "--queries", str(d / "q.npy"),
                "--out", str(d / "o.npy"), "--wrap", "mirror", "--backend", "cpu")
        want = np.load(d / "o.npy")
    b = ts.backend("cpu")
    t = b.texture3d(tex) if kind == "3d" else b.texture1d(tex)
    got = b.sample(t, q, wrap="mirror")
    differ = int((got.view(np.uint32) != want.view(np.uint32)).sum())
    print(f"{kind}: {differ} of {got.size} floats differ from the CLI's")
    assert got.shape == want.shape and differ == 0
    # (N,) queries for 1D are the same as (N, 1).
    if kind == "1d":
        assert np.array_equal(b.sample(t, q[:, 0].copy(), wrap="mirror"), got)


def test_gpu_equals_cpu_bit_for_bit_3d_and_1d():
    g = gpu_or_skip()
    c = ts.backend("cpu")
    rng = np.random.default_rng(7)
    vol = rng.random((8, 9, 10, 4), dtype=np.float32)
    q = rng.uniform(-1, 2, (20000, 3)).astype(np.float32)
    for filt in ["nearest", "linear"]:
        for wrap in ["repeat", "mirror", "clamp", "border"]:
            a = c.sample(c.texture3d(vol), q, filter=filt, wrap=wrap)
            bb = g.sample(g.texture3d(vol), q, filter=filt, wrap=wrap)
            assert np.array_equal(a.view(np.uint32), bb.view(np.uint32)), (filt, wrap)
    ramp = rng.random((64, 4), dtype=np.float32)
    u = rng.uniform(-1, 2, 5000).astype(np.float32)
    assert np.array_equal(
        c.sample(c.texture1d(ramp), u).view(np.uint32), g.sample(g.texture1d(ramp), u).view(np.uint32)
    )
    grads = rng.standard_normal((20000, 4)).astype(np.float32)
    tc = c.backward(c.texture3d(vol), q, grads)
    tg = g.backward(g.texture3d(vol), q, grads)
    assert tc.shape == (8, 9, 10, 4)
    assert np.array_equal(tc.view(np.uint32), tg.view(np.uint32))


def test_backward_3d_repeats_and_1d_has_none():
    b = ts.backend("cpu")
    rng = np.random.default_rng(8)
    vol = rng.random((4, 5, 6, 1), dtype=np.float32)
    t = b.texture3d(vol)
    q = rng.random((3000, 3), dtype=np.float32)
    g = rng.standard_normal((3000, 4)).astype(np.float32)
    first, dq = b.backward(t, q, g, coords=True)
    assert first.shape == (4, 5, 6, 1) and dq.shape == (3000, 3)
    # The texel gradient sums to the upstream red gradient (the weights sum to 1; clamp-free
    # queries inside [0, 1] with repeat).
    print(f"sum of texel gradient {first.sum():.6f} vs sum of red upstream {g[:, 0].sum():.6f}")
    assert abs(first.sum() - g[:, 0].astype(np.float64).sum()) <= 1e-3
    for _ in range(3):
        assert np.array_equal(b.backward(t, q, g).view(np.uint32), first.view(np.uint32))
    with pytest.raises(ValueError, match="1D"):
        b.backward(b.texture1d(np.zeros((4, 4), np.float32)), np.zeros(3, np.float32),
                   np.zeros((3, 4), np.float32))
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        b.sample(t, np.zeros((5, 2), np.float32))
    with pytest.raises(TypeError, match="Texture"):
        b.sample(np.zeros((4, 4), np.float32), np.zeros((5, 2), np.float32))
