"""Type stubs of the lucent module (see docs/python.md)."""

from os import PathLike
from typing import Any, Callable, Mapping, Optional, Sequence, Union, overload

import numpy
import numpy.typing as npt

_Path = Union[str, "PathLike[str]"]
_Array = npt.ArrayLike
_Material = Union[None, str, int, Mapping[str, Any]]

__version__: str

class SceneError(ValueError):
    """A problem in a scene: `str(e)` names file:line:column and quotes the line."""

    file: str
    line: Optional[int]
    column: Optional[int]
    message: str
    key: Optional[str]  # for Scene.from_dict: the place in the dict, e.g. "objects[2].sphere.radius"

class Scene:
    """A scene ready to render; see `load`, `Scene.from_dict` and `Scene.from_yaml`."""

    @staticmethod
    def from_dict(
        d: Mapping[str, Any], base_dir: Optional[_Path] = None, frame: Optional[int] = None
    ) -> Scene: ...
    @staticmethod
    def from_yaml(
        text: str,
        base_dir: Optional[_Path] = None,
        name: str = "<string>",
        frame: Optional[int] = None,
    ) -> Scene: ...
    @property
    def frame(self) -> Optional[int]: ...
    @property
    def fps(self) -> float: ...
    @property
    def alpha(self) -> bool: ...
    def render_size(
        self, width: Optional[int] = None, height: Optional[int] = None
    ) -> tuple[int, int]: ...
    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def spp(self) -> int: ...
    @property
    def max_depth(self) -> int: ...
    @property
    def primitives(self) -> int: ...
    @property
    def material_count(self) -> int: ...
    @property
    def materials(self) -> dict[str, int]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def stats(self) -> Optional[dict[str, float]]: ...
    def __len__(self) -> int: ...
    def add_material(self, spec: Mapping[str, Any], name: Optional[str] = None) -> int: ...
    def add_spheres(
        self,
        positions: _Array,
        radii: Union[float, _Array],
        colors: Optional[_Array] = None,
        material: _Material = None,
    ) -> int: ...
    def add_cylinders(
        self,
        start: _Array,
        end: _Array,
        radii: Union[float, _Array],
        colors: Optional[_Array] = None,
        material: _Material = None,
        capped: bool = True,
    ) -> int: ...
    def add_mesh(
        self,
        vertices: _Array,
        faces: _Array,
        normals: Optional[_Array] = None,
        color: Optional[_Array] = None,
        material: _Material = None,
        smooth: bool = True,
    ) -> int: ...
    @overload
    def render(
        self,
        width: Optional[int] = None,
        height: Optional[int] = None,
        spp: Optional[int] = None,
        max_depth: Optional[int] = None,
        aovs: None = None,
        threads: int = 0,
        seed: int = 0,
        progress: Optional[Callable[[int, int], object]] = None,
        region: Optional[tuple[int, int, int, int]] = None,
        integrator: Optional[str] = None,
        clamp: Optional[float] = None,
    ) -> npt.NDArray[numpy.float32]: ...
    @overload
    def render(
        self,
        width: Optional[int] = None,
        height: Optional[int] = None,
        spp: Optional[int] = None,
        max_depth: Optional[int] = None,
        aovs: Union[str, Sequence[str]] = ...,
        threads: int = 0,
        seed: int = 0,
        progress: Optional[Callable[[int, int], object]] = None,
        region: Optional[tuple[int, int, int, int]] = None,
        integrator: Optional[str] = None,
        clamp: Optional[float] = None,
    ) -> tuple[npt.NDArray[numpy.float32], dict[str, npt.NDArray[Any]]]: ...
    def write_image(self, path: _Path, image: _Array, alpha: Optional[_Array] = None) -> None: ...
    def render_png(
        self,
        width: Optional[int] = None,
        height: Optional[int] = None,
        spp: Optional[int] = None,
        integrator: Optional[str] = None,
    ) -> bytes: ...
    def preview(
        self,
        width: Optional[int] = None,
        height: Optional[int] = None,
        spp: Optional[int] = None,
        integrator: Optional[str] = None,
        display: Optional[Any] = None,
    ) -> bytes: ...
    def _repr_png_(self) -> bytes: ...

def load(path: _Path, frame: Optional[int] = None) -> Scene: ...
def write_image(
    path: _Path,
    image: _Array,
    alpha: Optional[_Array] = None,
    *,
    encoding: str = "linear",
    gamma: Optional[float] = None,
    exposure: float = 0.0,
    tonemap: str = "clamp",
    bit_depth: int = 8,
    exr: str = "float",
) -> None: ...
def encode_png(
    image: _Array,
    alpha: Optional[_Array] = None,
    *,
    encoding: str = "linear",
    gamma: Optional[float] = None,
    exposure: float = 0.0,
    tonemap: str = "clamp",
    bit_depth: int = 8,
) -> bytes: ...
def read_image(path: _Path) -> npt.NDArray[numpy.float32]: ...
def version() -> str: ...

class Image:
    array: npt.NDArray[numpy.float32]
    alpha: Optional[_Array]
    encoding: dict[str, Any]
    def __init__(self, array: _Array, alpha: Optional[_Array] = None, **encoding: Any) -> None: ...
    def __array__(self, dtype: Any = None, copy: Any = None) -> npt.NDArray[Any]: ...
    @property
    def shape(self) -> tuple[int, ...]: ...
    def save(self, path: _Path) -> None: ...
    def _repr_png_(self) -> bytes: ...
