"""The 2D and 3D backward passes against the CLI's (the Rust library's) bit for bit, and memory
and reference counts steady over 10,000 calls of the paths added beside `sample`: mip chains,
cube backward, sphere maps, procedurals, a plan applied, and the torch function."""

import pathlib
import sys
import tempfile

import numpy as np
import pytest

import texsample as ts
from test_sample import rng_texture, rng_uv, rss_bytes, run_cli


def differ(a, b):
    return int((np.asarray(a).view(np.uint32) != np.asarray(b).view(np.uint32)).sum())


@pytest.mark.parametrize("dims,filt,wrap", [(2, "linear", "repeat"), (2, "nearest", "clamp"),
                                            (2, "catmull-rom", "mirror"), (3, "linear", "border"),
                                            (3, "cubic-bspline", "repeat")])
def test_backward_bit_for_bit_with_the_rust_library(dims, filt, wrap):
    rng = np.random.default_rng(41)
    n = 20000
    if dims == 2:
        img = rng_texture(12, 20, 4, seed=41)
        q = rng_uv(n, seed=42)
    else:
        img = rng.random((5, 6, 7, 4), dtype=np.float32)
        q = rng.uniform(-0.5, 1.5, (n, 3)).astype(np.float32)
    q[:3] = np.nan if dims == 2 else [[np.nan, 0, 0], [1e7, 0, 0], [-1e-9, 0.5, 0.5]]
    g = rng.standard_normal((n, 4)).astype(np.float32)
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        np.save(d / "t.npy", img)
        np.save(d / "q.npy", q)
        np.save(d / "g.npy", g)
        run_cli("backward", "--texture", str(d / "t.npy"), "--queries", str(d / "q.npy"),
                "--grad-out", str(d / "g.npy"), "--out-texture", str(d / "dt.npy"),
                "--out-queries", str(d / "dq.npy"), "--filter", filt, "--wrap", wrap,
                "--border", "0.25,0.5,0.75,1", "--backend", "cpu")
        want_t, want_q = np.load(d / "dt.npy"), np.load(d / "dq.npy")
    b = ts.backend("cpu")
    t = b.texture2d(img) if dims == 2 else b.texture3d(img)
    dt, dq = b.backward(t, q, g, filter=filt, wrap=wrap, border=(0.25, 0.5, 0.75, 1), coords=True)
    m = differ(dt, want_t) + differ(dq, want_q)
    print(f"{dims}D backward {filt} {wrap}: {m} of {dt.size + dq.size} floats differ from the CLI's")
    assert dt.shape == want_t.shape and m == 0


def test_no_leak_over_ten_thousand_calls_of_the_other_paths():
    b = ts.backend("cpu", threads=1)
    img = rng_texture(16, 16, 4)
    chain = b.mipmap(b.texture2d(img))
    faces = np.random.default_rng(43).random((6, 4, 4, 4), dtype=np.float32)
    cube = b.cube(faces)
    uv = rng_uv(128)
    dirs = np.random.default_rng(44).standard_normal((128, 3)).astype(np.float32)
    g = np.ones((128, 4), np.float32)
    plan = ts.plan(img, rng_uv(512, lo=0, hi=1), max_error=0.1, calibration_ms=1).apply(b)
    try:
        import torch
        import texsample.torch  # noqa: F401

        tex_t = torch.tensor(img, requires_grad=True)
        uv_t = torch.tensor(uv)
    except ImportError:
        torch = None

    def calls():
        b.sample(chain, uv, lod=1.5)
        b.backward(chain, uv, g, grads=g)
        b.backward(cube, dirs, g, coords=True)
        b.sphere_map(b.texture2d(img), dirs)
        b.procedural("noise", dirs, frequency=3.0)
        plan.sample(uv)
        if torch is not None:
            ts.torch.sample(tex_t, uv_t).sum().backward()

    for _ in range(300):
        calls()
    refs = (sys.getrefcount(uv), sys.getrefcount(dirs), sys.getrefcount(chain), sys.getrefcount(img))
    before = rss_bytes()
    for _ in range(10000):
        calls()
    grown = rss_bytes() - before
    print(f"RSS grew {grown / 1e6:.2f} MB over 10,000 rounds of 6{'+torch' if torch else ''} calls")
    assert (sys.getrefcount(uv), sys.getrefcount(dirs), sys.getrefcount(chain), sys.getrefcount(img)) == refs
    assert grown < 8e6
