"""texsample: bulk texture queries on the CPU or the GPU, numpy in, numpy out.

>>> import numpy as np, texsample as ts
>>> b = ts.backend("cpu")
>>> t = b.texture2d(np.array([[[0.0], [1.0]]], dtype=np.float32))   # 1 x 2, one channel
>>> b.sample(t, np.array([[0.5, 0.5]], dtype=np.float32), wrap="clamp")
array([[0.5]], dtype=float32)

Every lookup releases the GIL. Errors: ValueError for a caller's mistake (the message says
what to change), TypeError for an array of the wrong dtype, GpuError for a device failure,
NoAdapter when backend("gpu") finds no adapter.
"""

from ._texsample import (
    Backend,
    GpuError,
    MipTexture2d,
    MipTextureCube,
    NoAdapter,
    Plan,
    PlannedTexture2d,
    Scene,
    Texture1d,
    Texture2d,
    Texture3d,
    TextureCube,
    backend,
    plan,
    srgb_decode,
    srgb_encode,
)



def __getattr__(name):
    # texsample.torch only where torch is installed, and only when asked for.
    if name == "torch":
        import importlib

        return importlib.import_module(".torch", __name__)
    raise AttributeError(f"module 'texsample' has no attribute {name!r}")


__all__ = [
    "srgb_decode",
    "srgb_encode",
    "Backend",
    "GpuError",
    "MipTexture2d",
    "MipTextureCube",
    "NoAdapter",
    "Plan",
    "PlannedTexture2d",
    "Scene",
    "Texture1d",
    "Texture2d",
    "Texture3d",
    "TextureCube",
    "backend",
    "plan",
]
