"""FAME-rs from Python: evolve segmented 3D shapes into functionally plausible hybrids.

The heavy work is Rust (``fame._native``); every long call releases the GIL. The main
entry points:

- :func:`load` reads a shape file; :class:`Shape` holds its parts, labels, semantic names
  and contacts;
- :meth:`KnowledgeBase.default` and :meth:`KnowledgeBase.score` judge how plausible a shape
  is as each category;
- :func:`evolve` breeds offspring generation by generation and returns the :class:`Run`,
  whose :attr:`Run.generations` hold every offspring with its lineage and scores;
- :func:`export_points` samples labelled points as numpy arrays (for segmentation
  networks);
- :mod:`fame.ray` runs each generation as shards on Ray, byte-identical to one process.

Errors arrive as :class:`FameError` (a ``ValueError``) for bad input, or
``FileNotFoundError`` / ``OSError`` for files, with a message naming the file and the field.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Optional, Sequence, Union

from . import _native
from ._native import (
    FameError,
    KnowledgeBase,
    Part,
    PointCloud,
    Score,
    Shape,
    export_points,
    known_labels,
    known_semantics,
    load,
)

__all__ = [
    "FameError",
    "Generation",
    "KnowledgeBase",
    "Lineage",
    "Offspring",
    "Part",
    "PointCloud",
    "Run",
    "Score",
    "Shape",
    "evolve",
    "export_points",
    "known_labels",
    "known_semantics",
    "load",
    "load_population",
]

__version__ = _native.__version__

PathLike = Union[str, "os.PathLike[str]"]


def load_population(path: PathLike) -> list[Shape]:
    """Reads a population file (``{"shapes": [library names]}``, as ``data/populations/``
    ships them): each name is looked up in the ``library/`` folder beside the file's folder.
    """
    path = Path(path)
    try:
        value = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise FameError(f"{path}: not valid JSON: {e}") from None
    names = value.get("shapes") if isinstance(value, dict) else None
    if not isinstance(names, list):
        raise FameError(f"{path}: shapes: missing, or not a list of names")
    library = path.resolve().parent.parent / "library"
    shapes = []
    for i, name in enumerate(names):
        if not isinstance(name, str):
            raise FameError(f"{path}: shapes[{i}]: not a string")
        found = sorted(library.glob(f"*/{name}.glb"))
        if not found:
            raise FameError(f"{path}: shapes[{i}]: no shape named {name!r} in {library}")
        shapes.append(load(found[0]))
    if len(shapes) < 2:
        raise FameError(
            f"{path}: shapes: a population needs at least two shapes, found {len(shapes)}"
        )
    return shapes


@dataclass(frozen=True)
class Lineage:
    """How an offspring was made: ``operation`` (``exchange``, ``insertion`` or
    ``insertion-as-exchange``) of the ``donor``'s parts ``incoming`` into the ``target``,
    replacing its parts ``removed``, then any ``further`` insertions (each a dict with the
    same keys and ``donor``)."""

    target: str
    donor: str
    operation: str
    removed: list[str]
    incoming: list[str]
    placement: Optional[str]
    further: list[dict] = field(default_factory=list)
    breaks_symmetry: bool = False


@dataclass(frozen=True)
class Offspring:
    """One offspring of a generation, best first (``rank`` 0)."""

    generation: int
    rank: int
    name: str
    path: Path
    plausibility: float
    multi_functionality: int
    per_category: dict[str, float]
    lineage: Lineage
    # The run the offspring belongs to: keeps a temporary run folder (fame.evolve without
    # `out`) alive while any of its offspring is used.
    _run: object = field(default=None, repr=False, compare=False)

    def load(self) -> Shape:
        """The offspring's shape (read from its GLB)."""
        return load(self.path)


@dataclass(frozen=True)
class Generation:
    """A completed generation: its ``counts`` (crossovers and what each filter removed, as
    ``run.json`` records them), its ``offspring`` best first, and the ranks ``selected`` as
    the next parents."""

    index: int
    counts: dict
    offspring: list[Offspring]
    selected: list[int]


class Run:
    """A run folder: the generations of an evolution, resumable, made in one process
    (:meth:`step`) or in shards (:meth:`write_shard` on any machine that sees the folder,
    then :meth:`merge_shards`) with byte-identical results. ``run.json`` and the layout are
    described in ``docs/formats.md``."""

    def __init__(self, native: _native.Run, owned: Optional[str] = None):
        self._native = native
        self._owned = owned

    @classmethod
    def create(
        cls,
        dir: PathLike,
        population: Sequence[Shape],
        *,
        labels: Iterable[str] = (),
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
    ) -> "Run":
        """Creates a run in ``dir`` (absent or empty) from ``population``; ``labels`` must be
        carried by every offspring (the paper's user constraints). Offspring pass every test
        of ``fame check`` (each part doing its job where it sits) unless ``paper_filters``,
        and are ranked by the whole-shape plausibility (the probability that a person keeps
        them) unless ``paper_ranking`` (the paper's best-subset score)."""
        return cls(
            _native.Run.create(
                os.fspath(dir),
                list(population),
                labels=list(labels),
                generations=generations,
                seed=seed,
                keep=keep,
                max_offspring=max_offspring,
                simplified=simplified,
                multi_functionality=multi_functionality,
                all_categories=all_categories,
                space_filter=space_filter,
                paper_filters=paper_filters,
                paper_ranking=paper_ranking,
            )
        )

    @classmethod
    def open(cls, dir: PathLike) -> "Run":
        """Opens an existing run (to read it, resume it, or run a shard of it)."""
        return cls(_native.Run.open(os.fspath(dir)))

    @property
    def dir(self) -> Path:
        """The run folder."""
        return Path(self._native.dir)

    @property
    def record(self) -> dict:
        """``run.json``, as a dict."""
        return json.loads(self._native.record_json())

    @property
    def next_generation(self) -> Optional[int]:
        """The index of the generation a step would make, ``None`` when complete."""
        return self._native.next_generation

    @property
    def is_complete(self) -> bool:
        """Whether the run has all its generations."""
        return self._native.is_complete

    def extend_to(self, generations: int) -> None:
        """Raises the number of generations (to evolve further after the run completed)."""
        self._native.extend_to(generations)

    def select_parents(self, ranks: Sequence[int]) -> None:
        """Makes the newest generation's offspring at ``ranks`` the next parents (the
        designer's picks)."""
        self._native.select_parents(list(ranks))

    def step(
        self, kb: Optional[KnowledgeBase] = None, threads: Optional[int] = None
    ) -> Optional[int]:
        """Evolves and records the next generation in this process; its index, or ``None``
        when the run was complete. ``threads`` limits the threads (all cores by default;
        the result is the same for any number)."""
        return self._native.step(kb, threads)

    def plan_shards(self, shards: int) -> list[tuple[int, int]]:
        """The next generation's shards: ``(start, end)`` ranges of its crossovers."""
        return self._native.plan_shards(shards)

    def write_shard(
        self,
        shards: int,
        shard: int,
        kb: Optional[KnowledgeBase] = None,
        threads: Optional[int] = None,
    ) -> dict:
        """Performs shard ``shard`` of ``shards`` of the next generation and writes its
        fragment atomically to ``shards/gen-NNN/KKK-of-NNN.json``; returns ``generation``,
        ``shard``, ``start``, ``end``, ``path``, ``bytes`` and ``valid``."""
        return self._native.write_shard(shards, shard, kb, threads)

    def shard_fragment(
        self,
        shards: int,
        shard: int,
        kb: Optional[KnowledgeBase] = None,
        threads: Optional[int] = None,
    ) -> bytes:
        """Performs shard ``shard`` of ``shards`` of the next generation and returns its
        fragment (JSON bytes), writing nothing: for a worker that does not share the run
        folder. The driver passes the bytes to :meth:`write_fragment`."""
        return self._native.shard_fragment(shards, shard, kb, threads)

    def write_fragment(self, fragment: bytes) -> Path:
        """Writes a fragment made by :meth:`shard_fragment` where :meth:`write_shard` would
        have written it; its path."""
        return Path(self._native.write_fragment(fragment))

    def parent_files(self) -> list[str]:
        """The files (relative to the run folder) of the next generation's parents: with
        ``run.json``, all that a shard reads."""
        record = self.record
        if not record["generations"]:
            return list(record["initial"])
        last = record["generations"][-1]
        return [last["offspring"][i]["file"] for i in last["selected"]]

    def written_shards(self, shards: int) -> list[int]:
        """The shards of a split into ``shards`` whose fragment is already written."""
        return self._native.written_shards(shards)

    def merge_shards(self, threads: Optional[int] = None) -> int:
        """Merges the fragments of the next generation, records it and removes them; the
        generation's index."""
        return self._native.merge_shards(threads)

    @property
    def generations(self) -> list[Generation]:
        """The completed generations, oldest first, each with its offspring best first."""
        out = []
        for g in self.record["generations"]:
            offspring = [
                Offspring(
                    generation=g["index"],
                    rank=rank,
                    name=o["name"],
                    path=self.dir / o["file"],
                    plausibility=o["plausibility"],
                    multi_functionality=o["multi_functionality"],
                    per_category=dict(o["per_category"]),
                    lineage=Lineage(
                        target=o["target"],
                        donor=o["donor"],
                        operation=o["operation"],
                        removed=o["removed"],
                        incoming=o["incoming"],
                        placement=o["placement"],
                        further=o.get("further", []),
                        breaks_symmetry=o.get("breaks_symmetry", False),
                    ),
                    _run=self,
                )
                for rank, o in enumerate(g["offspring"])
            ]
            out.append(Generation(g["index"], g["counts"], offspring, g["selected"]))
        return out

    def offspring(self) -> list[Offspring]:
        """Every offspring of every generation, generation by generation, best first."""
        return [o for g in self.generations for o in g.offspring]

    def close(self) -> None:
        """Removes the run folder if :func:`evolve` made it as a temporary one."""
        if self._owned is not None:
            shutil.rmtree(self._owned, ignore_errors=True)
            self._owned = None

    def __enter__(self) -> "Run":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Run(dir={str(self.dir)!r}, generations={len(self.record['generations'])})"


def evolve(
    population: Sequence[Shape],
    *,
    labels: Iterable[str] = (),
    generations: int = 3,
    seed: int = 0,
    keep: int = 4,
    out: Optional[PathLike] = None,
    kb: Optional[KnowledgeBase] = None,
    threads: Optional[int] = None,
    **settings,
) -> Run:
    """Evolves ``population`` for ``generations`` generations (the paper's Algorithm 1):
    every ordered pair of parents exchanges part groups, offspring that are invalid or lack
    ``labels`` are dropped, a diverse half is kept and ranked by functional plausibility,
    and the best ``keep`` become the next parents. Returns the :class:`Run`.

    The run is written to ``out`` (absent or empty) when given; otherwise to a temporary
    folder that :meth:`Run.close` (or the end of a ``with`` block) removes, or garbage
    collection once neither the run nor any of its offspring is referenced. ``settings`` are :meth:`Run.create`'s (``max_offspring``, ``simplified``,
    ``multi_functionality``, ``all_categories``, ``space_filter``, ``paper_filters``,
    ``paper_ranking``). The same seed gives the
    same run, byte for byte, for any ``threads``."""
    owned = None
    if out is None:
        owned = tempfile.mkdtemp(prefix="fame-run-")
        out = owned
    try:
        run = Run.create(
            out,
            population,
            labels=labels,
            generations=generations,
            seed=seed,
            keep=keep,
            **settings,
        )
        while not run.is_complete:
            run.step(kb, threads)
    except BaseException:
        if owned is not None:
            shutil.rmtree(owned, ignore_errors=True)
        raise
    run._owned = owned
    return run
