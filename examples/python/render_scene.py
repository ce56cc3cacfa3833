"""Render a shipped scene to a PNG through numpy: `Scene.load(path).render(backend)` gives
(H, W, 3) float32 linear RGB; written as 8-bit sRGB (`ts.srgb_encode`: each value's nearest
sRGB code, as the CLI's `texsample render` does) by a PNG writer of a dozen lines (zlib, no
imaging package).

    python3 examples/python/render_scene.py scenes/mirror_ball.toml out.png [--backend cpu|gpu]
        [--samples K] [--max-error E]
"""

import argparse
import pathlib
import struct
import time
import zlib

import numpy as np

import texsample as ts


def write_png(path, rgb8):
    h, w, c = rgb8.shape
    raw = b"".join(b"\x00" + rgb8[y].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2 if c == 3 else 6, 0, 0, 0)
    pathlib.Path(path).write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
                                   + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scene")
    p.add_argument("out")
    p.add_argument("--backend", default="auto")
    p.add_argument("--samples", type=int, default=1)
    p.add_argument("--max-error", type=float, help="plan every material under this error first")
    a = p.parse_args()
    b = ts.backend(a.backend)
    scene = ts.Scene.load(a.scene)
    t0 = time.perf_counter()
    if a.max_error is None:
        img = scene.render(b, samples=a.samples)
        note = f"{a.samples}x{a.samples} rays a pixel"
    else:
        r = scene.render_planned(b, max_error=a.max_error)
        img = r["image"]
        note = f"planned: max error {r['image_error'][0]:.3g} (default {r['default_error'][0]:.3g})"
        for plan in r["plans"]:
            print(f"  {plan['name']}: {plan['chosen']}")
    secs = time.perf_counter() - t0
    write_png(a.out, ts.srgb_encode(np.ascontiguousarray(img, dtype=np.float32)))
    w, h = scene.size
    print(f"{a.scene}: {w}x{h} on {b.describe()} in {secs:.2f} s ({note}) -> {a.out}")


if __name__ == "__main__":
    main()
