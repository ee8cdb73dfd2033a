"""The code blocks of docs/python.md run, in order, from the repository's root."""

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "python.md"


def blocks() -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", PAGE.read_text(), flags=re.S | re.M)


def test_the_python_guide_runs(monkeypatch, capsys):
    code = blocks()
    assert len(code) >= 6, "docs/python.md lost its examples"
    if not os.environ.get("FAME_REQUIRE_RAY"):
        pytest.importorskip("ray", reason="the guide's last example uses ray")
    monkeypatch.chdir(ROOT)
    namespace: dict = {"__name__": "docs_python"}
    for i, block in enumerate(code):
        exec(compile(block, f"{PAGE}:block {i}", "exec"), namespace)
    out = capsys.readouterr().out
    assert "Shape(name=\"chair_agam_0005\"" in out
    assert "labels[0]: no shape of the population has a part labelled \"flying\"" in out
    assert "offspring in" in out
