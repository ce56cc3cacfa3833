"""texsample from Python: the 2D lookup and its backward pass against an f64 numpy reference,
the Rust library's own results (the CLI, bit for bit), the other backend, and every error path.

Run: pip install ./python && pytest python/tests (from the repository root, after
`cargo test --release` or `cargo build --release -p texsample-cli`, which builds the CLI the
bit-for-bit tests compare with). With TEXSAMPLE_REQUIRE_GPU=1 a GPU test that finds no adapter
fails instead of skipping, as the Rust tests do.
"""

import os
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import pytest

import texsample as ts

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = ROOT / "target" / "release" / "texsample"


def gpu_or_skip():
    try:
        return ts.backend("gpu")
    except ts.NoAdapter as e:
        if os.environ.get("TEXSAMPLE_REQUIRE_GPU") == "1":
            pytest.fail(f"TEXSAMPLE_REQUIRE_GPU=1 but no GPU adapter: {e}")
        pytest.skip(f"no GPU adapter: {e}")


def rng_texture(h, w, c, seed=1):
    return np.random.default_rng(seed).random((h, w, c), dtype=np.float32)


def rng_uv(n, lo=-1.5, hi=2.5, seed=2):
    return np.random.default_rng(seed).uniform(lo, hi, (n, 2)).astype(np.float32)


def wrap_index(i, n, wrap):
    if wrap == "repeat":
        return np.mod(i, n)
    if wrap == "clamp":
        return np.clip(i, 0, n - 1)
    raise ValueError(wrap)


def bilinear_f64(img, uv, wrap):
    """The Vulkan rule in f64: x = u * W - 0.5, the four texels around it, wrapped."""
    h, w, _ = img.shape
    x = uv[:, 0].astype(np.float64) * w - 0.5
    y = uv[:, 1].astype(np.float64) * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    x0, y0 = x0.astype(np.int64), y0.astype(np.int64)
    img = img.astype(np.float64)

    def at(xi, yi):
        return img[wrap_index(yi, h, wrap), wrap_index(xi, w, wrap)]

    return (
        at(x0, y0) * (1 - fx) * (1 - fy)
        + at(x0 + 1, y0) * fx * (1 - fy)
        + at(x0, y0 + 1) * (1 - fx) * fy
        + at(x0 + 1, y0 + 1) * fx * fy
    )


@pytest.mark.parametrize("wrap", ["repeat", "clamp"])
@pytest.mark.parametrize("channels", [1, 4])
def test_bilinear_matches_f64_reference(wrap, channels):
    # Tolerance 2e-7: values in [0, 1], 24-bit weights; the f32 blend of four products rounds
    # a few times at 2^-24 each (the bound; docs/accuracy.md has the derivation).
    img = rng_texture(37, 53, channels)
    uv = rng_uv(20000)
    b = ts.backend("cpu")
    got = b.sample(b.texture2d(img), uv, filter="linear", wrap=wrap)
    want = bilinear_f64(img, uv, wrap)
    err = np.abs(got - want).max()
    print(f"bilinear {wrap} C={channels}: largest |texsample - f64| = {err:.3e}")
    assert got.shape == (20000, channels) and got.dtype == np.float32
    assert err <= 2e-7


def run_cli(*args):
    if not CLI.exists():
        pytest.fail(f"{CLI} is missing: build it first (cargo build --release -p texsample-cli)")
    subprocess.run([str(CLI), *args], check=True, capture_output=True)


@pytest.mark.parametrize("filt", ["nearest", "linear", "cubic-bspline"])
@pytest.mark.parametrize("dtype", [np.float32, np.uint8])
def test_bit_for_bit_with_the_rust_library(filt, dtype):
    # The same texture and queries through the CLI (the Rust library, CPU): the same bits.
    img = rng_texture(16, 24, 4)
    if dtype == np.uint8:
        img = (img * 255).astype(np.uint8)
    uv = rng_uv(5000)
    uv[:7] = [[np.nan, 0.5], [0.5, np.inf], [1e7, -1e-9], [-1e-9, 0.0], [0, 0], [1, 1], [0.5, 0.5]]
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        tex = img.astype(np.float32) / 255 if dtype == np.uint8 else img
        # The CLI takes float32 .npy textures as rgba32float; an 8-bit one goes as a PNG.
        if dtype == np.uint8:
            from_png = d / "t.png"
            write_png(from_png, img)
            texture = str(from_png)
        else:
            np.save(d / "t.npy", tex)
            texture = str(d / "t.npy")
        np.save(d / "q.npy", uv)
        # A color PNG reads as sRGB (rgba8unorm-srgb) by default, as its bytes with --color
        # linear: each against the same array given to texture2d with srgb=True / False.
        spaces = ["auto", "linear"] if dtype == np.uint8 else ["auto"]
        want = {}
        for space in spaces:
            run_cli("sample", "--texture", texture, "--queries", str(d / "q.npy"),
                    "--out", str(d / "o.npy"), "--filter", filt, "--wrap", "mirror",
                    "--backend", "cpu", "--border", "0.25,0.5,0.75,1", "--color", space)
            want[space] = np.load(d / "o.npy")
    b = ts.backend("cpu")
    for space in spaces:
        srgb = dtype == np.uint8 and space == "auto"
        tex = b.texture2d(img, srgb=True) if srgb else b.texture2d(img)
        got = b.sample(tex, uv, filter=filt, wrap="mirror", border=(0.25, 0.5, 0.75, 1))
        differ = int((got.view(np.uint32) != want[space].view(np.uint32)).sum())
        print(f"{filt} {np.dtype(dtype).name} ({space}): {differ} of {got.size} floats differ "
              "from the CLI's")
        assert differ == 0


def write_png(path, img):
    """An RGBA8 PNG without a dependency (zlib, one IDAT, filter 0 per row)."""
    import struct
    import zlib

    h, w, _ = img.shape
    raw = b"".join(b"\x00" + img[y].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw))
                     + chunk(b"IEND", b""))


def test_gpu_equals_cpu_bit_for_bit():
    g = gpu_or_skip()
    c = ts.backend("cpu")
    img = rng_texture(33, 17, 4)
    uv = rng_uv(30000)
    for filt in ["nearest", "linear", "catmull-rom"]:
        for wrap in ["repeat", "mirror", "clamp", "border"]:
            a = c.sample(c.texture2d(img), uv, filter=filt, wrap=wrap)
            bb = g.sample(g.texture2d(img), uv, filter=filt, wrap=wrap)
            differ = int((a.view(np.uint32) != bb.view(np.uint32)).sum())
            print(f"{filt} {wrap}: {differ} floats differ between cpu and gpu")
            assert differ == 0
    grads = np.random.default_rng(5).standard_normal((30000, 4)).astype(np.float32)
    tc, dqc = c.backward(c.texture2d(img), uv, grads, coords=True)
    tg, dqg = g.backward(g.texture2d(img), uv, grads, coords=True)
    assert np.array_equal(tc.view(np.uint32), tg.view(np.uint32))
    print(f"coordinate gradient: largest |cpu - gpu| = {np.abs(dqc - dqg).max():.3e}")


def test_backward_matches_f64_adjoint_and_repeats():
    # L = sum(g * sample): dL/dtexel is the bilinear weights scattered with g. Tolerance: the
    # fixed-point sum rounds each product to 2^-shift (far below 1e-5 for |g| <= 1 and 20000
    # queries on 12x10 texels, sums up to ~200).
    img = rng_texture(10, 12, 1)
    uv = rng_uv(20000)
    g = np.random.default_rng(3).uniform(-1, 1, (20000, 1)).astype(np.float32)
    b = ts.backend("cpu")
    t = b.texture2d(img)
    got = b.backward(t, uv, g, wrap="repeat")
    h, w, _ = img.shape
    want = np.zeros((h, w), np.float64)
    x = uv[:, 0].astype(np.float64) * w - 0.5
    y = uv[:, 1].astype(np.float64) * h - 0.5
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = x - np.floor(x), y - np.floor(y)
    g64 = g[:, 0].astype(np.float64)
    for dx, dy, wgt in [(0, 0, (1 - fx) * (1 - fy)), (1, 0, fx * (1 - fy)), (0, 1, (1 - fx) * fy),
                        (1, 1, fx * fy)]:
        np.add.at(want, (np.mod(y0 + dy, h), np.mod(x0 + dx, w)), wgt * g64)
    err = np.abs(got[:, :, 0] - want).max()
    print(f"texel gradient: largest |texsample - f64| = {err:.3e} (entries up to {np.abs(want).max():.1f})")
    assert err <= 1e-4
    again = [b.backward(t, uv, g, wrap="repeat") for _ in range(5)]
    assert all(np.array_equal(got.view(np.uint32), a.view(np.uint32)) for a in again)


def test_out_is_filled_in_place():
    b = ts.backend("cpu")
    t = b.texture2d(rng_texture(8, 8, 4))
    uv = rng_uv(1000)
    out = np.full((1000, 4), -7.0, np.float32)
    r = b.sample(t, uv, out=out)
    assert r is out
    assert np.array_equal(out, b.sample(t, uv))
    with pytest.raises(ValueError, match=r"shape \(1000, 4\)"):
        b.sample(t, uv, out=np.zeros((1000, 1), np.float32))
    with pytest.raises(ValueError, match="C-contiguous"):
        b.sample(t, uv, out=np.zeros((4, 1000), np.float32).T)
    with pytest.raises(TypeError, match="float32"):
        b.sample(t, uv, out=np.zeros((1000, 4), np.float64))


def test_non_contiguous_queries_are_converted_once():
    b = ts.backend("cpu")
    t = b.texture2d(rng_texture(8, 8, 4))
    uv = rng_uv(2000)
    strided = uv[::2]
    assert not strided.flags.c_contiguous
    assert np.array_equal(b.sample(t, strided), b.sample(t, np.ascontiguousarray(strided)))
    # A non-contiguous texture too.
    img = rng_texture(8, 16, 4)
    assert np.array_equal(
        b.sample(b.texture2d(img[:, ::2]), uv), b.sample(b.texture2d(img[:, ::2].copy()), uv)
    )


def test_error_paths():
    b = ts.backend("cpu")
    t = b.texture2d(rng_texture(4, 4, 4))
    uv = rng_uv(10)
    with pytest.raises(TypeError, match="float32"):
        b.sample(t, uv.astype(np.float64))
    with pytest.raises(TypeError, match="float32"):
        b.sample(t, [[0.5, 0.5]])
    with pytest.raises(ValueError, match=r"\(N, 2\).*got \(10, 3\)"):
        b.sample(t, np.zeros((10, 3), np.float32))
    with pytest.raises(ValueError, match=r"got \(20,\)"):
        b.sample(t, np.zeros(20, np.float32))
    with pytest.raises(ValueError, match="filter"):
        b.sample(t, uv, filter="bilinear")
    with pytest.raises(ValueError, match="wrap|repeat"):
        b.sample(t, uv, wrap="tile")
    with pytest.raises(ValueError, match="weight"):
        b.sample(t, uv, weight_bits=0)
    with pytest.raises(ValueError, match="3x3"):
        b.sample(t, uv, matrix=np.eye(2))
    with pytest.raises(ValueError):
        b.sample(t, uv, matrix=[[1, 0, 0], [0, 1, 0], [1, 0, 1]])  # not affine
    with pytest.raises(ValueError, match="C = 1 or 4"):
        b.texture2d(np.zeros((4, 4, 3), np.float32))
    with pytest.raises(TypeError, match="float32, uint8 or float16"):
        b.texture2d(np.zeros((4, 4, 4), np.int32))
    with pytest.raises(ValueError):
        b.texture2d(np.zeros((0, 4, 4), np.float32))
    with pytest.raises(ValueError, match="backend"):
        ts.backend("tpu")
    with pytest.raises(ValueError, match="rows"):
        b.backward(t, uv, np.zeros((9, 4), np.float32))
    with pytest.raises(ValueError):
        b.backward(t, uv, np.full((10, 4), np.nan, np.float32))


def test_nan_queries_give_the_border_and_empty_gives_empty():
    b = ts.backend("cpu")
    t = b.texture2d(rng_texture(4, 4, 4))
    uv = np.array([[np.nan, 0.5], [0.5, -np.inf], [np.nan, np.nan]], np.float32)
    for wrap in ["repeat", "mirror", "clamp", "border"]:
        got = b.sample(t, uv, wrap=wrap, border=(0.1, 0.2, 0.3, 0.4))
        assert np.array_equal(got, np.tile(np.float32([0.1, 0.2, 0.3, 0.4]), (3, 1)))
    empty = b.sample(t, np.zeros((0, 2), np.float32))
    assert empty.shape == (0, 4)


def test_texture_of_another_backend_is_refused():
    g = gpu_or_skip()
    c = ts.backend("cpu")
    img = rng_texture(4, 4, 4)
    with pytest.raises(ValueError, match="(?i)device|backend"):
        g.sample(c.texture2d(img), rng_uv(4))
    with pytest.raises(ValueError, match="(?i)device|backend"):
        c.sample(g.texture2d(img), rng_uv(4))


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_no_leak_over_ten_thousand_calls():
    b = ts.backend("cpu", threads=1)
    img = rng_texture(16, 16, 4)
    t = b.texture2d(img)
    uv = rng_uv(256)
    grads = np.ones((256, 4), np.float32)
    for _ in range(500):
        b.sample(t, uv)
        b.backward(t, uv, grads)
    refs = (sys.getrefcount(uv), sys.getrefcount(t), sys.getrefcount(img))
    before = rss_bytes()
    for _ in range(10000):
        b.sample(t, uv)  # 4 KiB a result: 40 MB if results leaked
        b.backward(t, uv, grads)
        b.texture2d(img)
    grown = rss_bytes() - before
    print(f"RSS grew {grown / 1e6:.2f} MB over 10,000 calls of sample + backward + texture2d")
    assert (sys.getrefcount(uv), sys.getrefcount(t), sys.getrefcount(img)) == refs
    assert grown < 8e6
