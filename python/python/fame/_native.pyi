"""Type stubs of fame._native, the Rust module behind the fame package."""

from os import PathLike
from pathlib import Path
from typing import Optional, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]

__version__: str

class FameError(ValueError):
    """Bad input to FAME-rs: the message names the file and the field."""

class Part:
    """One part of a shape."""

    @property
    def id(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def label(self) -> Optional[str]: ...
    @property
    def semantic(self) -> Optional[str]: ...
    @property
    def origin(self) -> Optional[str]: ...
    @property
    def vertices(self) -> npt.NDArray[np.float32]:
        """(n, 3) float32."""
    @property
    def faces(self) -> npt.NDArray[np.uint32]:
        """(m, 3) uint32 indices into the vertices."""

class Shape:
    """A segmented shape: parts with functionality labels and semantic names, and contacts."""

    @staticmethod
    def from_meshes(
        name: str, parts: list[dict], category: Optional[str] = None, seed: int = 0
    ) -> Shape:
        """A shape from meshes: each part a dict with ``vertices`` (n, 3), ``faces`` (m, 3)
        and the optional ``name``, ``label`` and ``semantic``; contacts detected, surface
        sampled."""

    @property
    def name(self) -> str: ...
    @property
    def categories(self) -> list[str]: ...
    @property
    def parts(self) -> list[Part]: ...
    @property
    def labels(self) -> list[str]: ...
    @property
    def semantics(self) -> list[str]: ...
    @property
    def contacts(self) -> list[tuple[int, int, tuple[float, float, float]]]:
        """(part index, part index, (x, y, z)); the indices are into ``parts``."""
    def save(self, path: _Path) -> None:
        """Writes the shape as GLB (to a temporary name, then renamed)."""
    def to_glb(self) -> bytes:
        """The shape as canonical GLB bytes (pickling uses them)."""
    @staticmethod
    def from_glb(data: bytes) -> Shape: ...
    def __len__(self) -> int: ...

class PointCloud:
    """Labelled surface points as numpy arrays."""

    @property
    def points(self) -> npt.NDArray[np.float32]:
        """(n, 3) positions."""
    @property
    def normals(self) -> npt.NDArray[np.float32]:
        """(n, 3) unit normals."""
    @property
    def part(self) -> npt.NDArray[np.uint32]:
        """(n,) index into the shape's parts."""
    @property
    def label(self) -> npt.NDArray[np.int32]:
        """(n,) index into ``label_names``, -1 for none."""
    @property
    def semantic(self) -> npt.NDArray[np.int32]:
        """(n,) index into ``semantic_names``, -1 for none."""
    @property
    def label_names(self) -> list[str]: ...
    @property
    def semantic_names(self) -> list[str]: ...
    def __len__(self) -> int: ...

class Score:
    """How a shape scores against the knowledge base."""

    @property
    def plausibility(self) -> float: ...
    @property
    def paper_plausibility(self) -> float: ...
    @property
    def multi_functionality(self) -> int: ...
    @property
    def failed_tests(self) -> list[str]: ...
    @property
    def findings(self) -> list[str]: ...
    @property
    def category(self) -> Optional[str]: ...
    @property
    def parts(self) -> list[str]: ...
    @property
    def per_category(self) -> dict[str, float]: ...

class KnowledgeBase:
    """Category functionality models."""

    @staticmethod
    def default() -> KnowledgeBase: ...
    @staticmethod
    def load(path: _Path) -> KnowledgeBase: ...
    @property
    def categories(self) -> list[str]: ...
    def score(self, shape: Shape, simplified: bool = False, ranking: str = "whole") -> Score: ...

class Run:
    """A run folder (the Python layer's fame.Run wraps it)."""

    @staticmethod
    def create(
        dir: _Path,
        population: list[Shape],
        *,
        labels: list[str] = ...,
        generations: int = 3,
        seed: int = 0,
        keep: int = 4,
        max_offspring: int = 4096,
        simplified: bool = False,
        multi_functionality: bool = False,
        all_categories: bool = False,
        space_filter: bool = False,
        paper_filters: bool = False,
        paper_ranking: bool = False,
    ) -> Run: ...
    @staticmethod
    def open(dir: _Path) -> Run: ...
    @property
    def dir(self) -> Path: ...
    def record_json(self) -> str: ...
    @property
    def next_generation(self) -> Optional[int]: ...
    @property
    def is_complete(self) -> bool: ...
    def extend_to(self, generations: int) -> None: ...
    def select_parents(self, ranks: list[int]) -> None: ...
    def step(
        self, kb: Optional[KnowledgeBase] = None, threads: Optional[int] = None
    ) -> Optional[int]: ...
    def plan_shards(self, shards: int) -> list[tuple[int, int]]: ...
    def write_shard(
        self,
        shards: int,
        shard: int,
        kb: Optional[KnowledgeBase] = None,
        threads: Optional[int] = None,
    ) -> dict: ...
    def shard_fragment(
        self,
        shards: int,
        shard: int,
        kb: Optional[KnowledgeBase] = None,
        threads: Optional[int] = None,
    ) -> bytes: ...
    def write_fragment(self, fragment: bytes) -> Path: ...
    def written_shards(self, shards: int) -> list[int]: ...
    def merge_shards(self, threads: Optional[int] = None) -> int: ...

def load(path: _Path) -> Shape:
    """Reads a shape file, adding contacts and surface samples when it has none."""

def export_points(shape: Shape, n: int = 2048, seed: int = 0) -> PointCloud:
    """Samples n labelled surface points."""

def known_labels() -> list[str]: ...
def known_semantics() -> list[str]: ...
