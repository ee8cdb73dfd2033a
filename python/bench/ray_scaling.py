"""Throughput of one generation in one process against Ray with 1 and 2 workers, and what a
shard costs beyond its work. The figures of docs/scaling.md's "Ray" section.

    python python/bench/ray_scaling.py [--repeat 2] [--json out.json]

Run from the repository's root, with the wheel installed (docs/python.md) and ray. The
generation is large17's first with sitting and leaning required, uncapped (the one
scripts/shard-costs.sh times), so the rows compare with that page's. Each row is the best of
--repeat runs; Ray's start-up (ray.init) is not counted, its task dispatch is.
"""

import argparse
import json
import os
import platform
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import fame
import fame.ray

LABELS = ["sitting", "leaning"]


def one_process(population, threads):
    out = Path(tempfile.mkdtemp()) / "run"
    try:
        run = fame.Run.create(out, population, labels=LABELS, generations=1)
        started = time.perf_counter()
        run.step(threads=threads)
        seconds = time.perf_counter() - started
        g = run.generations[0]
        return {"seconds": seconds, "offspring": len(g.offspring), "crossovers": g.counts["generated"],
                "valid": g.counts["kept"], "tree": tree(out)}
    finally:
        shutil.rmtree(out.parent)


def with_ray(population, tasks, shards, storage="shared"):
    out = Path(tempfile.mkdtemp()) / "run"
    reports = []
    try:
        # The run is made first, as one_process makes it: the rows time the generation.
        fame.Run.create(out, population, labels=LABELS, generations=1)
        started = time.perf_counter()
        run = fame.ray.augment(population, out, target=1, tasks=tasks, shards=shards, storage=storage,
                               on_generation=lambda run, r: reports.append(r))
        seconds = time.perf_counter() - started
        (report,) = reports
        g = run.generations[0]
        work = sum(report["shard_seconds"].values())
        return {"seconds": seconds, "offspring": len(g.offspring), "crossovers": g.counts["generated"],
                "valid": g.counts["kept"], "shard_work": work, "merge": report["merge_seconds"],
                "slowest_shard": max(report["shard_seconds"].values()), "tree": tree(out)}
    finally:
        shutil.rmtree(out.parent)


def tree(root):
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def best(rows):
    return min(rows, key=lambda r: r["seconds"])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    import ray

    population = fame.load_population("data/populations/large17.json")
    rows = {}
    rows["one process, 1 thread"] = best([one_process(population, 1) for _ in range(args.repeat)])
    rows["one process, 2 threads"] = best([one_process(population, 2) for _ in range(args.repeat)])
    for cpus, cases in ((1, [(1, 1, "shared")]), (2, [(2, 2, "shared"), (2, 8, "shared"), (2, 8, "object-store")])):
        ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False)
        # A first generation starts the workers (imports fame in them), as a cluster
        # that has been up would have.
        with_ray(population[:4], cpus, cpus)
        for tasks, shards, storage in cases:
            name = f"Ray, {cpus} worker{'s' if cpus > 1 else ''}, {shards} shard{'s' if shards > 1 else ''}"
            if storage != "shared":
                name += f", {storage}"
            rows[name] = best([with_ray(population, tasks, shards, storage) for _ in range(args.repeat)])
        ray.shutdown()
    reference = rows["one process, 1 thread"]
    identical = all(r["tree"] == reference["tree"] for r in rows.values())
    base = rows["one process, 1 thread"]["seconds"]
    print(f"large17 + {','.join(LABELS)}, generation 1: {reference['crossovers']} crossovers, "
          f"{reference['valid']} valid, {reference['offspring']} offspring kept; "
          f"every row's run byte-identical: {'yes' if identical else 'NO'}")
    print("| how | seconds | offspring / s | crossovers / s | vs one process, 1 thread | shards' work (sum) | extra work of sharding | merge | workers idle or dispatching |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    out = {}
    for name, r in rows.items():
        extra = ["", "", "", ""]
        if "shard_work" in r:
            workers = 1 if name.startswith("Ray, 1 ") else 2
            # The shards score every valid offspring (one process scores the kept half):
            # their summed work against one process on one thread.
            more = r["shard_work"] / base - 1
            # The generation's time beyond its shards' work spread over the workers and the
            # merge: unequal shards (a worker waiting), task dispatch, the driver's checks.
            # With one worker it is Ray's own cost.
            idle = r["seconds"] - r["shard_work"] / workers - r["merge"]
            extra = [f"{r['shard_work']:.2f} s", f"{more:+.0%}", f"{r['merge']:.2f} s",
                     f"{idle:.2f} s ({idle / r['seconds']:.1%})"]
        print(f"| {name} | {r['seconds']:.2f} | {r['offspring'] / r['seconds']:.1f} | "
              f"{r['crossovers'] / r['seconds']:.0f} | {base / r['seconds']:.2f}× | " + " | ".join(extra) + " |")
        out[name] = {k: v for k, v in r.items() if k != "tree"}
    if args.json:
        meta = {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                "commit": subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                         text=True).stdout.strip(), "identical": identical}
        args.json.write_text(json.dumps({"meta": meta, "rows": out}, indent=1))


if __name__ == "__main__":
    main()
