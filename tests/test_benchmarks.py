"""The benchmarks still import: each script's module level (its imports and constants) runs, not
its main(), which takes minutes (stable-baselines3, which two of them use, is imported inside).
A script may import another (its folder is on the path, as when it is run). chapter_times's
revision, whose student edition it makes with that revision's own sbrlib, is tried on HEAD."""

import importlib.util
from pathlib import Path

import pytest

BENCHMARKS = sorted((Path(__file__).resolve().parents[1] / "benchmarks").glob("*.py"))


@pytest.mark.parametrize("script", BENCHMARKS, ids=lambda path: path.stem)
def test_a_benchmark_imports(script, monkeypatch):
    monkeypatch.syspath_prepend(str(script.parent))
    spec = importlib.util.spec_from_file_location(f"benchmark_{script.stem}", script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert callable(module.main)


def test_chapter_times_makes_a_revision_s_student_edition_with_that_revision_s_sbrlib(
        monkeypatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS[0].parent))
    spec = importlib.util.spec_from_file_location("benchmark_chapter_times",
                                                  BENCHMARKS[0].parent / "chapter_times.py")
    chapter_times = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(chapter_times)
    with chapter_times.revision("HEAD") as tree:
        chapter = tree / "notebooks" / "01_discounted_rewards.ipynb"
        student = chapter_times.edition(chapter, True, tree)
        solution = chapter_times.edition(chapter, False, tree)
    stubs = [c for c in student.cells if "NotImplementedError" in c.source]
    assert stubs and not [c for c in solution.cells if "NotImplementedError" in c.source]
