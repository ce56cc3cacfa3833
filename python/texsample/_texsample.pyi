# Type stubs of the extension module (python/src/lib.rs); python/tests/test_stubs.py holds them to it.
from typing import List, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

Filter = Literal["nearest", "linear", "cubic-bspline", "catmull-rom", "cubic-a75"]
WrapMode = Literal["repeat", "mirror", "clamp", "border"]

class GpuError(RuntimeError): ...
class NoAdapter(GpuError): ...

class Texture1d:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

class Texture2d:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

class Texture3d:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

class TextureCube:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

class MipTexture2d:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

class MipTextureCube:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

Texture = Union[Texture1d, Texture2d, Texture3d, TextureCube, MipTexture2d, MipTextureCube]
PerQuery = Union[float, npt.NDArray[np.float32]]
TexelArray = npt.NDArray[Union[np.float32, np.uint8, np.float16]]

class Backend:
    @property
    def name(self) -> str: ...
    def describe(self) -> str: ...
    def texture1d(self, img: TexelArray) -> Texture1d: ...
    def texture2d(self, img: TexelArray) -> Texture2d: ...
    def texture3d(self, img: TexelArray) -> Texture3d: ...
    def cube(self, faces: TexelArray) -> TextureCube: ...
    def cube_from_cross(self, img: TexelArray) -> TextureCube: ...
    @overload
    def mipmap(self, texture: Texture2d) -> MipTexture2d: ...
    @overload
    def mipmap(self, texture: TextureCube) -> MipTextureCube: ...
    def prefilter(self, cube: TextureCube) -> MipTextureCube: ...
    def sample(
        self,
        texture: Texture,
        queries: npt.NDArray[np.float32],
        *,
        filter: Filter = "linear",
        wrap: WrapMode = "repeat",
        wrap_v: Optional[WrapMode] = None,
        wrap_w: Optional[WrapMode] = None,
        border: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        matrix: Optional[npt.ArrayLike] = None,
        weight_bits: int = 24,
        seamless: bool = False,
        lod: Optional[PerQuery] = None,
        grads: Optional[npt.NDArray[np.float32]] = None,
        cones: Optional[npt.NDArray[np.float32]] = None,
        roughness: Optional[PerQuery] = None,
        mip_filter: Literal["nearest", "linear"] = "linear",
        max_aniso: int = 1,
        lod_bias: float = 0.0,
        min_lod: Optional[float] = None,
        max_lod: Optional[float] = None,
        cone_scale: float = 1.0,
        out: Optional[npt.NDArray[np.float32]] = None,
    ) -> npt.NDArray[np.float32]: ...
    @overload
    def backward(
        self,
        texture: Union[Texture2d, Texture3d, TextureCube, MipTexture2d, MipTextureCube],
        queries: npt.NDArray[np.float32],
        grad_out: npt.NDArray[np.float32],
        *,
        filter: Filter = "linear",
        wrap: WrapMode = "repeat",
        wrap_v: Optional[WrapMode] = None,
        wrap_w: Optional[WrapMode] = None,
        border: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        matrix: Optional[npt.ArrayLike] = None,
        weight_bits: int = 24,
        seamless: bool = False,
        lod: Optional[PerQuery] = None,
        grads: Optional[npt.NDArray[np.float32]] = None,
        cones: Optional[npt.NDArray[np.float32]] = None,
        mip_filter: Literal["nearest", "linear"] = "linear",
        max_aniso: int = 1,
        lod_bias: float = 0.0,
        min_lod: Optional[float] = None,
        max_lod: Optional[float] = None,
        cone_scale: float = 1.0,
        coords: Literal[False] = False,
    ) -> Union[npt.NDArray[np.float32], List[npt.NDArray[np.float32]]]: ...
    @overload
    def backward(
        self,
        texture: Union[Texture2d, Texture3d, TextureCube, MipTexture2d, MipTextureCube],
        queries: npt.NDArray[np.float32],
        grad_out: npt.NDArray[np.float32],
        *,
        filter: Filter = "linear",
        wrap: WrapMode = "repeat",
        wrap_v: Optional[WrapMode] = None,
        wrap_w: Optional[WrapMode] = None,
        border: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        matrix: Optional[npt.ArrayLike] = None,
        weight_bits: int = 24,
        seamless: bool = False,
        lod: Optional[PerQuery] = None,
        grads: Optional[npt.NDArray[np.float32]] = None,
        cones: Optional[npt.NDArray[np.float32]] = None,
        mip_filter: Literal["nearest", "linear"] = "linear",
        max_aniso: int = 1,
        lod_bias: float = 0.0,
        min_lod: Optional[float] = None,
        max_lod: Optional[float] = None,
        cone_scale: float = 1.0,
        coords: Literal[True],
    ) -> Tuple[Union[npt.NDArray[np.float32], List[npt.NDArray[np.float32]]], npt.NDArray[np.float32]]: ...

def backend(kind: Literal["cpu", "gpu", "auto"] = "auto", threads: Optional[int] = None) -> Backend: ...
