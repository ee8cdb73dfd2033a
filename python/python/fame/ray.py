"""Data augmentation sharded on Ray: each generation's crossovers are split into shards, Ray
tasks run them (on a laptop, or on every machine of a cluster that sees the run folder),
and the driver merges them into the generation, byte-identical to one process.

Each shard's fragment is a file of the run folder (``shards/gen-NNN/KKK-of-NNN.json``),
written to a temporary name and renamed. With ``storage="shared"`` (the default) the tasks
read the run folder and write their fragments there, so it must be a path every node sees.
With ``storage="object-store"`` nothing is shared but Ray's object store: the driver sends
``run.json`` and the parents' files with the tasks, each task works in a temporary folder of
its own and returns its fragments, and the driver writes them into the run folder as they
arrive. A task killed part-way is rerun by Ray
(``max_retries``) and writes the same bytes; a driver restarted on the same folder resumes:
it keeps the recorded generations and the fragments already written, and runs only the
missing shards. Nothing is duplicated or lost.

``ray`` is imported when :func:`augment` runs, so ``import fame.ray`` works without it.
"""

from __future__ import annotations

import functools
import os
import tempfile
import time
from pathlib import Path, PurePosixPath
from typing import Iterable, Optional, Sequence

import fame

__all__ = ["augment", "pack_run", "run_shards", "run_shards_packed"]


@functools.lru_cache(maxsize=4)
def _knowledge_base(path: str, modified: int) -> fame.KnowledgeBase:
    """A knowledge base file, read once per worker process (and again if it changes)."""
    return fame.KnowledgeBase.load(path)


def run_shards(
    run_dir: str,
    generation: int,
    shards: int,
    indices: Sequence[int],
    kb_path: Optional[str] = None,
    threads: Optional[int] = 1,
) -> list[dict]:
    """The body of one Ray task (also usable from any other engine): opens the run, checks
    that its next generation is ``generation``, writes the fragments of shards ``indices``
    of ``shards``, and returns what each wrote (with its ``seconds``)."""
    run = _open_for(run_dir, generation)
    kb = _knowledge_base(kb_path, os.stat(kb_path).st_mtime_ns) if kb_path else None
    out = []
    for k in indices:
        started = time.perf_counter()
        written = run.write_shard(shards, k, kb, threads)
        written["path"] = os.fspath(written["path"])
        written["seconds"] = time.perf_counter() - started
        out.append(written)
    return out


def pack_run(run: fame.Run) -> dict[str, bytes]:
    """``run.json`` and the files of the next generation's parents, by path relative to the
    run folder: all that a shard of the next generation reads (for
    :func:`run_shards_packed`)."""
    files = ["run.json"] + run.parent_files()
    return {name: (run.dir / name).read_bytes() for name in files}


def run_shards_packed(
    files: dict[str, bytes],
    generation: int,
    shards: int,
    indices: Sequence[int],
    kb: Optional[bytes] = None,
    threads: Optional[int] = 1,
) -> list[dict]:
    """The body of one task that shares no folder with the driver: rebuilds the run from
    ``files`` (:func:`pack_run`) in a temporary folder, performs shards ``indices`` of
    ``shards`` of ``generation`` and returns, per shard, its ``shard`` number, its
    ``fragment`` (JSON bytes, for :meth:`fame.Run.write_fragment`) and its ``seconds``.
    ``kb`` is a knowledge base file's content (default: the built-in one)."""
    with tempfile.TemporaryDirectory(prefix="fame-shard-") as tmp:
        root = Path(tmp) / "run"
        for name, data in files.items():
            relative = PurePosixPath(name)
            if relative.is_absolute() or ".." in relative.parts:
                raise fame.FameError(f"files: {name!r} is not a path inside the run folder")
            path = root.joinpath(*relative.parts)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        model = None
        if kb is not None:
            kb_file = Path(tmp) / "kb.json"
            kb_file.write_bytes(kb)
            model = fame.KnowledgeBase.load(kb_file)
        run = _open_for(os.fspath(root), generation)
        out = []
        for k in indices:
            started = time.perf_counter()
            fragment = run.shard_fragment(shards, k, model, threads)
            out.append({"shard": k, "fragment": fragment, "seconds": time.perf_counter() - started})
        return out


def _open_for(run_dir: str, generation: int) -> fame.Run:
    """The run, checked to have ``generation`` as its next one (a complete run is extended
    in memory only, as `fame evolve --shards` does: the driver's merge records it)."""
    run = fame.Run.open(run_dir)
    have = len(run.record["generations"])
    if have != generation - 1:
        raise fame.FameError(
            f"{run_dir}: generation: the task is for generation {generation}, "
            f"but the run has {have} generations"
        )
    run.extend_to(generation)
    return run


def augment(
    population: Sequence[fame.Shape],
    out: "os.PathLike[str] | str",
    *,
    target: int = 100_000,
    max_generations: Optional[int] = None,
    labels: Iterable[str] = (),
    seed: int = 0,
    keep: int = 4,
    tasks: Optional[int] = None,
    shards: Optional[int] = None,
    threads_per_task: int = 1,
    kb_path: Optional["os.PathLike[str] | str"] = None,
    max_retries: int = 3,
    storage: str = "shared",
    on_generation=None,
    **settings,
) -> fame.Run:
    """Evolves ``population`` in the run folder ``out`` until its generations hold at least
    ``target`` offspring (or ``max_generations`` are made, or a generation has fewer than
    two parents for the next), each generation split into ``shards`` shards run by
    ``tasks`` Ray tasks (both default to the cluster's CPUs divided by
    ``threads_per_task``), then merged here. Returns the :class:`fame.Run`.

    When ``out`` already holds a run, it is resumed (its own settings hold; ``population``
    and the settings are not used). ``settings`` are :meth:`fame.Run.create`'s. The result
    equals :func:`fame.evolve` with as many generations, byte for byte, for any
    ``tasks``, ``shards`` and ``threads_per_task``. ``kb_path`` names a knowledge base file
    (default: the built-in one); with ``storage="shared"`` every task must be able to read
    it, with ``"object-store"`` it travels with the tasks.
    ``on_generation(run, report)`` is called after each merge, ``report`` a dict with the
    ``generation``, its ``offspring`` count, the ``seconds`` it took, the number of
    ``shards``, the shards this driver ``ran`` and those it ``reused`` (written before a
    restart), each shard's ``shard_seconds`` inside its task, and the ``merge_seconds``."""
    import ray

    if target < 1:
        raise fame.FameError("target: must be at least 1")
    if max_generations is not None and max_generations < 1:
        raise fame.FameError("max_generations: must be at least 1")
    if threads_per_task < 1:
        raise fame.FameError("threads_per_task: must be at least 1")
    if storage not in ("shared", "object-store"):
        raise fame.FameError(f"storage: {storage!r} is neither 'shared' nor 'object-store'")
    if not ray.is_initialized():
        ray.init()
    if tasks is None:
        cpus = int(ray.cluster_resources().get("CPU", 1))
        tasks = max(1, cpus // threads_per_task)
    if tasks < 1:
        raise fame.FameError("tasks: must be at least 1")
    if shards is None:
        shards = tasks
    if shards < 1:
        raise fame.FameError("shards: must be at least 1")
    out = Path(out)
    if (out / "run.json").is_file():
        run = fame.Run.open(out)
    else:
        run = fame.Run.create(
            out,
            population,
            labels=labels,
            generations=1,
            seed=seed,
            keep=keep,
            **settings,
        )
    kb = os.fspath(kb_path) if kb_path is not None else None
    options = {"num_cpus": threads_per_task, "max_retries": max_retries}
    task = ray.remote(**options)(run_shards)
    packed_task = ray.remote(**options)(run_shards_packed)
    kb_bytes = None
    while True:
        generations = run.record["generations"]
        made = sum(len(g["offspring"]) for g in generations)
        if run.is_complete:
            if made >= target:
                break
            if max_generations is not None and len(generations) >= max_generations:
                break
            if generations and len(generations[-1]["selected"]) < 2:
                break
            run.extend_to(len(generations) + 1)
        index = run.next_generation
        started = time.perf_counter()
        written = set(run.written_shards(shards))
        todo = [k for k in range(shards) if k not in written]
        groups = [todo[t::tasks] for t in range(tasks) if todo[t::tasks]]
        if storage == "shared":
            refs = [
                task.remote(os.fspath(run.dir), index, shards, g, kb, threads_per_task)
                for g in groups
            ]
            done = [w for ws in ray.get(refs) for w in ws]
        else:
            if kb is not None and kb_bytes is None:
                kb_bytes = ray.put(Path(kb).read_bytes())
            files = ray.put(pack_run(run))
            pending = [
                packed_task.remote(files, index, shards, g, kb_bytes, threads_per_task)
                for g in groups
            ]
            done = []
            # Each task's fragments are written as it finishes, so a driver that dies keeps
            # what finished.
            while pending:
                ready, pending = ray.wait(pending, num_returns=1)
                for w in ray.get(ready[0]):
                    run.write_fragment(w.pop("fragment"))
                    done.append(w)
        merge_started = time.perf_counter()
        run.merge_shards()
        merge_seconds = time.perf_counter() - merge_started
        if on_generation is not None:
            report = {
                "generation": index,
                "offspring": len(run.record["generations"][-1]["offspring"]),
                "seconds": time.perf_counter() - started,
                "shards": shards,
                "ran": todo,
                "reused": sorted(written),
                "shard_seconds": {w["shard"]: w["seconds"] for w in done},
                "merge_seconds": merge_seconds,
            }
            on_generation(run, report)
    return run
