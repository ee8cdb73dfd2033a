"""fame.ray: generations sharded over Ray tasks equal one process, byte for byte, and a run
survives killed tasks and a restarted driver."""

import os
from pathlib import Path

import pytest

import fame
import fame.ray
from conftest import assert_same_tree

# CI installs ray and sets FAME_REQUIRE_RAY=1, so these tests cannot skip there.
if os.environ.get("FAME_REQUIRE_RAY"):
    import ray
else:
    ray = pytest.importorskip("ray", reason="ray is not installed (pip install ray)")


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def reference(mixed4, tmp_path_factory) -> Path:
    """The two generations made in one process."""
    out = tmp_path_factory.mktemp("reference") / "run"
    fame.evolve(mixed4, generations=2, seed=11, out=out)
    return out


def test_a_two_generation_augmentation_over_four_tasks_equals_one_process(
    mixed4, reference, tmp_path
):
    seen = []
    run = fame.ray.augment(
        mixed4,
        tmp_path / "ray",
        target=10**9,
        max_generations=2,
        seed=11,
        tasks=4,
        on_generation=lambda run, report: seen.append(report),
    )
    assert [r["generation"] for r in seen] == [1, 2]
    assert all(r["ran"] == [0, 1, 2, 3] and r["reused"] == [] for r in seen)
    assert [g.index for g in run.generations] == [1, 2]
    assert run.generations[1].offspring
    assert_same_tree(reference, run.dir)


def test_the_target_stops_the_augmentation(mixed4, tmp_path):
    run = fame.ray.augment(mixed4, tmp_path / "ray", target=1, seed=11, tasks=2, shards=3)
    # The first generation reaches one offspring.
    assert len(run.generations) == 1 and run.generations[0].offspring


def test_a_killed_task_is_rerun_and_changes_nothing(mixed4, reference, tmp_path):
    """A task whose worker dies is rerun by Ray: the fragment is written once, the same."""
    marker = tmp_path / "killed-once"

    @ray.remote(max_retries=2)
    def dies_once(run_dir, generation, shards, indices):
        if not marker.exists():
            marker.write_text("killed")
            os._exit(1)
        return fame.ray.run_shards(run_dir, generation, shards, indices)

    run = fame.Run.create(tmp_path / "run", mixed4, generations=2, seed=11)
    for generation in (1, 2):
        refs = [dies_once.remote(str(run.dir), generation, 4, [k]) for k in range(4)]
        written = [w for ws in ray.get(refs) for w in ws]
        assert sorted(w["shard"] for w in written) == [0, 1, 2, 3]
        run.merge_shards()
    assert marker.exists()
    assert_same_tree(reference, run.dir)


def test_a_restarted_driver_resumes_without_redoing_or_losing_work(
    mixed4, reference, tmp_path
):
    out = tmp_path / "ray"
    # A driver that died after generation 1, and after one task of generation 2 had
    # written its fragment while another was writing (its temporary file is left).
    fame.evolve(mixed4, generations=1, seed=11, out=out)
    run = fame.Run.open(out)
    run.extend_to(2)
    written = run.write_shard(4, 2)
    stray = Path(written["path"]).with_name(".001-of-004.json.tmp-99999")
    stray.write_bytes(b"half a fragm")
    reports = []
    run = fame.ray.augment(
        mixed4,
        out,
        target=10**9,
        max_generations=2,
        tasks=4,
        on_generation=lambda run, report: reports.append(report),
    )
    # Generation 1 was kept; of generation 2 only the missing shards ran.
    assert [(r["generation"], r["ran"], r["reused"]) for r in reports] == [(2, [0, 1, 3], [2])]
    assert_same_tree(reference, run.dir)
    assert not stray.exists()


def test_bad_arguments_are_refused(mixed4, tmp_path):
    with pytest.raises(fame.FameError, match="target"):
        fame.ray.augment(mixed4, tmp_path / "a", target=0)
    with pytest.raises(fame.FameError, match="threads_per_task"):
        fame.ray.augment(mixed4, tmp_path / "b", threads_per_task=0)
    # A task for the wrong generation refuses to write.
    run = fame.Run.create(tmp_path / "c", mixed4, generations=1)
    with pytest.raises(fame.FameError, match="generation: the task is for generation 2"):
        fame.ray.run_shards(str(run.dir), 2, 2, [0])


def test_tasks_score_with_a_knowledge_base_file(mixed4, data, tmp_path):
    """A knowledge base named by path (every task reads it) scores as the built-in one."""
    shipped = data.parent / "fame-func" / "model" / "default-kb.json"
    stepped = fame.Run.create(tmp_path / "stepped", mixed4, generations=1, max_offspring=40)
    stepped.step()
    run = fame.Run.create(tmp_path / "sharded", mixed4, generations=1, max_offspring=40)
    refs = [
        ray.remote(fame.ray.run_shards).remote(str(run.dir), 1, 2, [k], str(shipped))
        for k in range(2)
    ]
    ray.get(refs)
    run.merge_shards()
    assert_same_tree(stepped.dir, run.dir)


def test_with_the_object_store_alone_the_run_is_the_same(mixed4, reference, tmp_path):
    """Tasks that share no folder with the driver: the run travels in Ray's object store,
    and the fragments come back to the driver."""
    seen = []
    run = fame.ray.augment(
        mixed4,
        tmp_path / "ray",
        target=10**9,
        max_generations=2,
        seed=11,
        tasks=3,
        shards=5,
        storage="object-store",
        on_generation=lambda run, report: seen.append(report),
    )
    assert [sorted(r["shard_seconds"]) for r in seen] == [[0, 1, 2, 3, 4]] * 2
    assert_same_tree(reference, run.dir)
    with pytest.raises(fame.FameError, match="storage"):
        fame.ray.augment(mixed4, tmp_path / "x", storage="s3")


def test_a_packed_run_holds_what_a_shard_reads(mixed4, tmp_path):
    run = fame.evolve(mixed4, generations=1, seed=11, out=tmp_path / "run")
    packed = fame.ray.pack_run(run)
    selected = run.generations[0].selected
    assert sorted(packed) == sorted(
        ["run.json"] + [f"gen-001/{rank:04}.glb" for rank in selected]
    )
    run.extend_to(2)
    (one,) = fame.ray.run_shards_packed(packed, 2, 2, [1])
    assert one["shard"] == 1
    written = run.write_fragment(one["fragment"])
    assert written.name == "001-of-002.json"
    assert run.written_shards(2) == [1]
    with pytest.raises(fame.FameError, match="not a path inside the run folder"):
        fame.ray.run_shards_packed({"../evil": b""}, 2, 2, [0])
    with pytest.raises(fame.FameError, match="fragment: not a fragment"):
        run.write_fragment(b"{}")
