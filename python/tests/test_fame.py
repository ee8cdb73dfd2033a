"""The fame module: shapes, scores, points, runs, errors, the GIL and the type stubs."""

import ast
import inspect
import threading
from pathlib import Path

import numpy as np
import pytest

import fame
from conftest import assert_same_tree


def test_a_library_shape_loads_with_parts_labels_and_contacts(chair):
    assert chair.name == "chair_agam_0005"
    assert chair.categories == ["chair"]
    assert len(chair) == len(chair.parts) >= 4
    assert "sitting" in chair.labels
    assert {"seat", "leg"} <= set(chair.semantics)
    names = [p.name for p in chair.parts]
    assert len(set(names)) == len(names)
    for part in chair.parts:
        assert part.vertices.dtype == np.float32 and part.vertices.shape[1] == 3
        assert part.faces.dtype == np.uint32 and part.faces.shape[1] == 3
        assert part.faces.max() < len(part.vertices)
    assert chair.contacts
    for a, b, (x, y, z) in chair.contacts:
        assert 0 <= a < len(chair.parts) and 0 <= b < len(chair.parts) and a != b
        assert np.isfinite([x, y, z]).all()
    assert "chair_agam_0005" in repr(chair)


def test_a_saved_shape_reads_back(chair, tmp_path):
    path = tmp_path / "copy.glb"
    chair.save(path)
    again = fame.load(path)
    assert [p.name for p in again.parts] == [p.name for p in chair.parts]
    assert again.labels == chair.labels
    for a, b in zip(again.parts, chair.parts):
        np.testing.assert_array_equal(a.vertices, b.vertices)


def test_errors_name_the_file_and_the_field(tmp_path):
    missing = tmp_path / "absent.glb"
    with pytest.raises(FileNotFoundError, match="absent.glb"):
        fame.load(missing)
    broken = tmp_path / "broken.glb"
    broken.write_bytes(b"glTF not really")
    with pytest.raises(fame.FameError, match="broken.glb"):
        fame.load(broken)
    odd = tmp_path / "shape.xyz"
    odd.write_text("1 2 3\n")
    with pytest.raises(fame.FameError, match="shape.xyz"):
        fame.load(odd)
    population = tmp_path / "pop.json"
    population.write_text('{"shapes": [3]}')
    with pytest.raises(fame.FameError, match=r"pop.json: shapes\[0\]: not a string"):
        fame.load_population(population)
    population.write_text('{"shapes": ["chair_nowhere"]}')
    with pytest.raises(fame.FameError, match=r"pop.json: shapes\[0\]: no shape named"):
        fame.load_population(population)
    # FameError is a ValueError, so generic handlers catch it.
    assert issubclass(fame.FameError, ValueError)


def test_the_default_knowledge_base_scores_a_chair_as_a_chair(chair):
    kb = fame.KnowledgeBase.default()
    assert "chair" in kb.categories
    score = kb.score(chair)
    assert score.category == "chair"
    assert 0.0 <= score.plausibility <= 1.0
    assert set(score.per_category) <= set(kb.categories)
    # The paper's plausibility is its category's score; the whole-shape ranking (the
    # default) judges a real chair plausible, and every part of it works in place.
    assert score.per_category["chair"] == pytest.approx(score.paper_plausibility)
    assert score.plausibility > 0.5
    assert score.failed_tests == [] and score.findings == []
    paper = kb.score(chair, ranking="paper")
    assert paper.plausibility == pytest.approx(score.paper_plausibility)
    assert paper.paper_plausibility == paper.plausibility
    with pytest.raises(fame.FameError, match="ranking"):
        kb.score(chair, ranking="best")
    assert set(score.parts) <= {p.name for p in chair.parts} and score.parts
    # Deterministic, and the simplified matching is a different method.
    assert kb.score(chair).plausibility == score.plausibility
    assert 0.0 <= kb.score(chair, simplified=True).plausibility <= 1.0


def test_points_are_labelled_numpy_arrays(chair):
    cloud = fame.export_points(chair, n=1024, seed=3)
    assert len(cloud) == 1024
    assert cloud.points.shape == (1024, 3) and cloud.points.dtype == np.float32
    assert cloud.normals.shape == (1024, 3)
    np.testing.assert_allclose(np.linalg.norm(cloud.normals, axis=1), 1.0, atol=1e-4)
    assert cloud.label.dtype == np.int32 and cloud.semantic.dtype == np.int32
    assert cloud.label_names[: len(fame.known_labels())] == fame.known_labels()
    # Every point carries its part's label and semantic name.
    for i in range(0, 1024, 37):
        part = chair.parts[cloud.part[i]]
        label = cloud.label_names[cloud.label[i]] if cloud.label[i] >= 0 else None
        semantic = cloud.semantic_names[cloud.semantic[i]] if cloud.semantic[i] >= 0 else None
        assert (label, semantic) == (part.label, part.semantic)
    # The points lie on the shape: inside its bounding box.
    vertices = np.concatenate([p.vertices for p in chair.parts])
    assert (cloud.points >= vertices.min(0) - 1e-4).all()
    assert (cloud.points <= vertices.max(0) + 1e-4).all()
    # Seeded.
    np.testing.assert_array_equal(fame.export_points(chair, n=1024, seed=3).points, cloud.points)
    assert not np.array_equal(fame.export_points(chair, n=1024, seed=4).points, cloud.points)
    with pytest.raises(fame.FameError, match="n:"):
        fame.export_points(chair, n=0)


def test_evolve_returns_offspring_with_lineage_and_scores(mixed4):
    parents = {s.name for s in mixed4}
    with fame.evolve(mixed4, generations=1, seed=1, max_offspring=60) as run:
        folder = run.dir
        (generation,) = run.generations
        assert generation.index == 1
        assert generation.counts["generated"] == 60 and generation.counts["capped"]
        offspring = generation.offspring
        assert offspring and len(offspring) == len(run.offspring())
        assert [o.rank for o in offspring] == list(range(len(offspring)))
        scores = [o.plausibility for o in offspring]
        assert scores == sorted(scores, reverse=True)
        for o in offspring:
            assert o.lineage.target in parents and o.lineage.donor in parents
            assert o.lineage.operation in {"exchange", "insertion", "insertion-as-exchange"}
            assert o.lineage.incoming
            assert 0.0 <= o.plausibility <= 1.0
        shape = offspring[0].load()
        assert shape.name == offspring[0].name
        assert len(generation.selected) == min(4, len(offspring))
    # The temporary run folder is removed at the end of the `with` block.
    assert not folder.exists()


def test_labels_constrain_every_offspring(mixed4):
    with fame.evolve(mixed4, labels=["rolling"], generations=1, max_offspring=60) as run:
        offspring = run.offspring()
        assert offspring
        assert all("rolling" in o.load().labels for o in offspring)
    with pytest.raises(fame.FameError, match=r"labels\[0\]"):
        fame.evolve(mixed4, labels=["flying"], generations=1)


def test_a_run_is_the_same_for_any_thread_count(mixed4, tmp_path):
    # Uncapped: the tests of `fame check` keep about one crossover in twenty, and the
    # second generation needs parents.
    one = fame.evolve(mixed4, generations=2, seed=5, out=tmp_path / "one", threads=1)
    two = fame.evolve(mixed4, generations=2, seed=5, out=tmp_path / "two", threads=2)
    assert one.record["generations"][1]["offspring"]
    assert_same_tree(one.dir, two.dir)
    # A given folder is the user's: evolve leaves it.
    one.close()
    assert (tmp_path / "one" / "run.json").is_file()


def test_shards_merge_to_the_same_generation_as_a_step(mixed4, tmp_path):
    stepped = fame.Run.create(tmp_path / "stepped", mixed4, generations=1, max_offspring=60)
    stepped.step()
    sharded = fame.Run.create(tmp_path / "sharded", mixed4, generations=1, max_offspring=60)
    plan = sharded.plan_shards(3)
    assert plan[0][0] == 0 and plan[-1][1] == 60
    assert all(a[1] == b[0] for a, b in zip(plan, plan[1:]))
    for k in (2, 0, 1):
        written = sharded.write_shard(3, k, threads=1)
        assert (written["start"], written["end"]) == plan[k]
        assert Path(written["path"]).is_file()
    assert sharded.written_shards(3) == [0, 1, 2]
    assert sharded.merge_shards() == 1
    assert not (tmp_path / "sharded" / "shards").exists()
    assert_same_tree(stepped.dir, sharded.dir)


def test_a_merge_with_a_missing_shard_names_it(mixed4, tmp_path):
    run = fame.Run.create(tmp_path / "run", mixed4, generations=1, max_offspring=30)
    run.write_shard(3, 1)
    with pytest.raises(fame.FameError, match="shards 0, 2 of 3 are missing"):
        run.merge_shards()
    with pytest.raises(fame.FameError, match="shard: 3 is not below"):
        run.write_shard(3, 3)


def test_long_calls_release_the_gil(mixed4, tmp_path):
    """While a generation runs in Rust, another Python thread keeps running."""
    run = fame.Run.create(tmp_path / "run", mixed4, generations=1)
    finished = threading.Event()
    ticks = [0]

    def count():
        while not finished.is_set():
            ticks[0] += 1

    counter = threading.Thread(target=count)
    counter.start()
    try:
        before = ticks[0]
        run.step(threads=1)
        during = ticks[0] - before
    finally:
        finished.set()
        counter.join()
    # With the GIL held for the whole generation (seconds), the counter would get at most
    # a switch interval's worth of ticks before the call and none during it.
    assert during > 100_000, during


def test_the_type_stubs_match_the_module():
    stub = Path(fame._native.__file__).with_name("_native.pyi")
    tree = ast.parse(stub.read_text())
    declared = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            declared[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")
            }
        elif isinstance(node, ast.FunctionDef):
            declared[node.name] = None
    public = {n for n in dir(fame._native) if not n.startswith("_")}
    assert set(declared) == public
    for name, members in declared.items():
        obj = getattr(fame._native, name)
        if members is None:
            assert callable(obj), name
            continue
        if issubclass(obj, BaseException):
            continue
        actual = {m for m in dir(obj) if not m.startswith("_")}
        assert members == actual, f"{name}: stubs {sorted(members ^ actual)} differ"
    # Every function's stubbed parameters are the native ones.
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            params = [a.arg for a in node.args.args + node.args.kwonlyargs]
            native = list(inspect.signature(getattr(fame._native, node.name)).parameters)
            assert params == native, node.name


def test_the_package_is_typed():
    assert (Path(fame.__file__).with_name("py.typed")).is_file()


def test_a_knowledge_base_file_loads_and_bad_ones_are_named(chair, tmp_path, data):
    shipped = data.parent / "fame-func" / "model" / "default-kb.json"
    kb = fame.KnowledgeBase.load(shipped)
    assert kb.categories == fame.KnowledgeBase.default().categories
    assert kb.score(chair).plausibility == fame.KnowledgeBase.default().score(chair).plausibility
    bad = tmp_path / "kb.json"
    bad.write_text('{"format": "something else"}')
    with pytest.raises(fame.FameError, match="kb.json"):
        fame.KnowledgeBase.load(bad)
    with pytest.raises(FileNotFoundError, match="absent.json"):
        fame.KnowledgeBase.load(tmp_path / "absent.json")


def _box(x0, y0, z0, x1, y1, z1):
    v = np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)])
    f = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
         [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    return v, np.array(f)


def test_a_shape_from_numpy_meshes_is_prepared_and_scored():
    seat_v, seat_f = _box(-0.2, -0.2, 0.40, 0.2, 0.2, 0.45)
    parts = [{"vertices": seat_v, "faces": seat_f, "name": "seat", "label": "sitting", "semantic": "seat"}]
    for k, (x, y) in enumerate([(-0.2, -0.2), (0.17, -0.2), (-0.2, 0.17), (0.17, 0.17)]):
        v, f = _box(x, y, 0.0, x + 0.03, y + 0.03, 0.40)
        parts.append({"vertices": v.astype(np.float32), "faces": f.astype(np.uint32),
                      "name": f"leg_{k}", "label": "support", "semantic": "leg"})
    stool = fame.Shape.from_meshes("my_stool", parts, category="stool")
    assert stool.categories == ["stool"] and len(stool) == 5
    assert stool.labels == ["sitting", "support"]
    # Each leg touches the seat.
    touching = {tuple(sorted((a, b))) for a, b, _ in stool.contacts}
    assert {(0, k) for k in range(1, 5)} <= touching
    assert len(fame.export_points(stool, n=256)) == 256
    assert 0.0 <= fame.KnowledgeBase.default().score(stool).plausibility <= 1.0


def test_bad_meshes_are_named_by_part_and_field():
    v, f = _box(0, 0, 0, 1, 1, 1)
    with pytest.raises(fame.FameError, match=r"parts\[0\].faces\[2\]: vertex index 8"):
        fame.Shape.from_meshes("s", [{"vertices": v, "faces": np.where(f == 7, 8, f)}])
    with pytest.raises(fame.FameError, match=r"parts\[0\].vertices: 2 columns"):
        fame.Shape.from_meshes("s", [{"vertices": v[:, :2], "faces": f}])
    with pytest.raises(fame.FameError, match=r"parts\[0\].faces: missing"):
        fame.Shape.from_meshes("s", [{"vertices": v}])
    with pytest.raises(fame.FameError, match=r"parts\[0\].label"):
        fame.Shape.from_meshes("s", [{"vertices": v, "faces": f, "label": ""}])
    with pytest.raises(fame.FameError, match=r"parts\[0\].vertices"):
        fame.Shape.from_meshes("s", [{"vertices": "not numbers", "faces": f}])
    with pytest.raises(fame.FameError, match="parts: a shape needs at least one part"):
        fame.Shape.from_meshes("s", [])


def test_offspring_keep_a_temporary_run_alive(mixed4):
    import gc

    offspring = fame.evolve(mixed4, generations=1, max_offspring=30).offspring()
    gc.collect()
    assert offspring and offspring[0].path.is_file()
    assert offspring[0].load().name == offspring[0].name
    folder = offspring[0].path.parent.parent
    del offspring
    gc.collect()
    assert not folder.exists(), "the temporary run folder is removed with its last user"


def test_shapes_pickle_through_their_glb_bytes(chair):
    import pickle

    again = pickle.loads(pickle.dumps(chair))
    assert again.to_glb() == chair.to_glb()
    assert [p.name for p in again.parts] == [p.name for p in chair.parts]
    assert again.contacts == chair.contacts
    assert fame.KnowledgeBase.default().score(again).plausibility == (
        fame.KnowledgeBase.default().score(chair).plausibility
    )
    with pytest.raises(fame.FameError, match="GLB bytes"):
        fame.Shape.from_glb(b"not a glb")
