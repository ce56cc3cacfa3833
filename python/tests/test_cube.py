"""Cube maps from Python: the CLI (the Rust library) bit for bit, the GPU bit for bit, the cross
layout equal to its six faces, and the directions that pick no face."""

import pathlib
import tempfile

import numpy as np
import pytest

import texsample as ts
from test_sample import gpu_or_skip, run_cli


def faces_and_dirs(seed=9, side=8, n=20000):
    rng = np.random.default_rng(seed)
    faces = rng.random((6, side, side, 4), dtype=np.float32)
    dirs = rng.standard_normal((n, 3)).astype(np.float32)
    dirs[:6] = [[1, 1, 1], [0, 0, 0], [np.nan, 0, 1], [1e7, -1e-9, 0], [-1e-9, 0, 0], [0, 1, 1]]
    return faces, dirs


def save_faces(d, faces):
    """The six faces as f0.npy .. f5.npy in folder d, for the CLI's --faces: their paths, joined."""
    names = []
    for i in range(6):
        np.save(d / f"f{i}.npy", faces[i])
        names.append(str(d / f"f{i}.npy"))
    return ",".join(names)


def cross_of(faces):
    s = faces.shape[1]
    cross = np.zeros((3 * s, 4 * s, faces.shape[3]), faces.dtype)
    at = {2: (0, 1), 1: (1, 0), 4: (1, 1), 0: (1, 2), 5: (1, 3), 3: (2, 1)}
    for f, (r, c) in at.items():
        cross[r * s:(r + 1) * s, c * s:(c + 1) * s] = faces[f]
    return cross


@pytest.mark.parametrize("filt,seamless", [("nearest", False), ("linear", False), ("linear", True)])
def test_bit_for_bit_with_the_rust_library(filt, seamless):
    faces, dirs = faces_and_dirs()
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        names = save_faces(d, faces)
        np.save(d / "d.npy", dirs)
        args = ["cube", "--faces", names, "--dirs", str(d / "d.npy"),
                "--out", str(d / "o.npy"), "--filter", filt, "--backend", "cpu"]
        run_cli(*args, *(["--seamless"] if seamless else []))
        want = np.load(d / "o.npy")
    b = ts.backend("cpu")
    got = b.sample(b.cube(faces), dirs, filter=filt, seamless=seamless)
    differ = int((got.view(np.uint32) != want.view(np.uint32)).sum())
    print(f"cube {filt} seamless={seamless}: {differ} of {got.size} floats differ from the CLI's")
    assert differ == 0


def test_cross_equals_faces_and_gpu_equals_cpu():
    faces, dirs = faces_and_dirs(seed=10)
    c = ts.backend("cpu")
    a = c.sample(c.cube(faces), dirs, seamless=True)
    x = c.sample(c.cube_from_cross(cross_of(faces)), dirs, seamless=True)
    assert np.array_equal(a.view(np.uint32), x.view(np.uint32))
    g = gpu_or_skip()
    for filt, seamless in [("nearest", False), ("linear", False), ("linear", True)]:
        a = c.sample(c.cube(faces), dirs, filter=filt, seamless=seamless)
        bb = g.sample(g.cube(faces), dirs, filter=filt, seamless=seamless)
        differ = int((a.view(np.uint32) != bb.view(np.uint32)).sum())
        print(f"cube {filt} seamless={seamless}: {differ} floats differ between cpu and gpu")
        assert differ == 0


def test_no_face_gives_the_border_and_errors():
    faces, _ = faces_and_dirs()
    b = ts.backend("cpu")
    t = b.cube(faces)
    assert (t.width, t.height, t.depth, t.channels) == (8, 8, 6, 4)
    dirs = np.array([[0, 0, 0], [np.nan, 1, 0], [np.inf, 0, 0]], np.float32)
    got = b.sample(t, dirs, border=(0.5, 0.25, 0.125, 1))
    print("no-face directions:", got.tolist())
    assert np.array_equal(got[:2], np.tile(np.float32([0.5, 0.25, 0.125, 1]), (2, 1)))
    with pytest.raises(ValueError, match="6, S, S"):
        b.cube(faces[:5])
    with pytest.raises(ValueError):
        b.cube(np.zeros((6, 4, 5, 4), np.float32))  # faces not square
    with pytest.raises(ValueError):
        b.cube_from_cross(np.zeros((9, 13, 4), np.float32))
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        b.sample(t, np.zeros((4, 2), np.float32))
    with pytest.raises(ValueError, match="seamless"):
        b.sample(b.texture2d(faces[0]), np.zeros((4, 2), np.float32), seamless=True)
    with pytest.raises(ValueError, match="grad_out"):
        b.backward(t, np.ones((4, 3), np.float32), np.ones((4, 1), np.float32))
