"""Shared fixtures: the repository's shipped data (the tests run from a clone)."""

from pathlib import Path

import pytest

import fame

DATA = Path(__file__).resolve().parents[2] / "data"


@pytest.fixture(scope="session")
def data() -> Path:
    return DATA


@pytest.fixture(scope="session")
def chair() -> fame.Shape:
    return fame.load(DATA / "library" / "chair" / "chair_agam_0005.glb")


@pytest.fixture(scope="session")
def mixed4() -> list:
    return fame.load_population(DATA / "populations" / "mixed4.json")


def tree_bytes(root: Path) -> dict:
    """Every file under ``root`` (relative path -> bytes)."""
    return {
        p.relative_to(root).as_posix(): p.read_bytes()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def assert_same_tree(a: Path, b: Path) -> None:
    left, right = tree_bytes(a), tree_bytes(b)
    assert sorted(left) == sorted(right), "the two runs hold different files"
    differ = [name for name in left if left[name] != right[name]]
    assert not differ, f"files that differ: {differ}"
