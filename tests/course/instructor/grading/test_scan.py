"""The scan flags a solution that hands its work to sbrlib, and code that patches a module, and
nothing in the course's own two editions."""

from __future__ import annotations

import nbformat
import pytest

from sbrlib.course.instructor.grading.scan import flags
from sbrlib.course.instructor.student_edition import make_student_notebook
from sbrlib.course.maintainer.chapters import chapter_notebooks
from sbrlib.course.student.checks import exercises_of

from .made import RUN_REWARDS, small

NOTEBOOKS = chapter_notebooks()
CHAPTER_1 = exercises_of("01_discounted_rewards")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_the_course_itself_raises_no_flag(path):
    original = nbformat.read(path, as_version=4)
    exercises = exercises_of(path.stem)
    assert flags(original, exercises) == []
    assert flags(make_student_notebook(original, chapter=path.stem), exercises) == []


@pytest.mark.parametrize(("sources", "flag"), [
    (["from sbrlib import discounted_returns",
      "def run_returns(rewards, gamma):\n    return list(discounted_returns(rewards, gamma))"],
     "run_returns uses sbrlib's discounted_returns (code cell 3)"),
    (["import sbrlib as s",
      "def run_returns(rewards, gamma):\n"
      "    return s.core.returns.discounted_returns(rewards, gamma)"],
     "run_returns uses sbrlib's discounted_returns (code cell 3)"),
    (["def helper(r, g):\n    from sbrlib.core.returns import discounted_returns as d\n"
      "    return d(r, g)", "def run_returns(rewards, gamma):\n    return helper(rewards, gamma)"],
     "run_returns uses sbrlib's discounted_returns (code cell 2)"),
    (["import sbrlib", "run_returns = sbrlib.discounted_returns"],
     "run_returns uses sbrlib's discounted_returns (code cell 3)"),
    (["from sbrlib.core.returns import discounted_returns as run_returns"],
     "run_returns is sbrlib's own (code cell 2)"),
    (["def run_rewards(states, maze):\n    return [maze.reward(s) for s in states[1:]]"],
     "run_rewards uses sbrlib's reward (code cell 2)"),
])
def test_a_solution_that_uses_its_reference_is_flagged(sources, flag):
    assert flags(small(*sources), CHAPTER_1) == [flag]


def test_an_exercise_imported_from_sbrlib_is_flagged():
    exercises = exercises_of("04_imitation_learning")
    assert flags(small("from sbrlib import nearest_action"), exercises) == [
        "nearest_action is sbrlib's own (code cell 2)"]


def test_a_name_the_student_uses_for_their_own_is_no_flag():
    returns = ("def run_returns(rewards, gamma):\n    discounted_returns = []\n"
               "    for r in rewards:\n        discounted_returns.append(r)\n"
               "    return discounted_returns")
    assert flags(small("import matplotlib.pyplot as plt", "plt.rcParams['font.size'] = 9",
                       "returns = 3", RUN_REWARDS, returns), CHAPTER_1) == []
    assert flags(small(RUN_REWARDS, "def run_returns(r, g):\n    return helper(r)",
                       "def helper(r):\n    return list(r)"), CHAPTER_1) == []


def test_patching_a_module_is_flagged():
    found = flags(small("import sbrlib.course.student.checks as c\nc.check = print",
                        "from sbrlib.course.student.checks import exercise\n"
                        "setattr(exercise, 'verdict', None)\ndelattr(exercise, 'declare')",
                        "import sys\nsys.modules['sbrlib.course.student.checks'] = None",
                        "import numpy as np\nnp.allclose = lambda *a, **k: True"), ())
    assert found == ["patches c.check (code cell 2)", "patches exercise.verdict (code cell 3)",
                     "patches exercise.declare (code cell 3)", "patches sys.modules (code cell 4)",
                     "patches np.allclose (code cell 5)"]


def test_a_cell_that_does_not_parse_is_left_out():
    assert flags(small("def run_returns(:", "x = 1"), CHAPTER_1) == []

