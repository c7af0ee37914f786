"""The exercises as an nbgrader assignment (``course/``), end to end.

In a temporary copy of the course tree: ``nbgrader generate_assignment`` makes
the student version, which must hold no solution text and no hidden test and
must be the committed ``notebooks/07_exercises.ipynb``; two students submit it
(``submitted/<student>/exercises/``), one with the source's solution code in
every answer cell, one with wrong or missing answers in some exercises, and
``nbgrader autograde`` must give the first full marks and the second zero for
exactly those exercises.  nbgrader runs as ``sys.executable -m nbgrader``, so
the test uses this environment's nbgrader and kernel.
"""

from __future__ import annotations

import importlib.util
import json
import re
import time
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
pytest.importorskip("nbgrader")


def _load_make_notebooks():
    spec = importlib.util.spec_from_file_location("make_notebooks", ROOT / "course" / "make_notebooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


make = _load_make_notebooks()
SOURCE_NB = nbformat.read(make.SOURCE, as_version=4)


def _meta(cell) -> dict:
    return cell.metadata.get("nbgrader", {})


def _solution_region(source: str) -> list[str]:
    """The lines between the solution markers of one cell."""
    lines, inside, out = source.split("\n"), False, []
    for line in lines:
        if make.BEGIN_SOLUTION in line:
            inside = True
        elif make.END_SOLUTION in line:
            inside = False
        elif inside:
            out.append(line)
    return out


ANSWER_CELLS = {_meta(c)["grade_id"]: c for c in SOURCE_NB.cells if _meta(c).get("solution")}
CHECK_CELLS = {_meta(c)["grade_id"]: c for c in SOURCE_NB.cells if _meta(c).get("grade")}
# exercise id -> the answer name its answer cell sets (first line: `<name> = None  # your value, <unit>`)
ANSWER_NAMES = {
    gid.removesuffix("_answer"): re.match(r"(\w+) = None", cell.source).group(1) for gid, cell in ANSWER_CELLS.items()
}

# Wrong answers, appended to the correct solution (so they are wrong for sure, whatever the model gives).
WRONG = {
    "ex1": "klingel_frequency_hz = 1.3 * klingel_frequency_hz",
    "ex4": "critical_speed_kmh = critical_speed_kmh + 20.0",
    "ex5": "dominant_dof_label = next(lab for lab in result.labels if lab != dominant_dof_label)",
    "ex6": 'yaw_damping_effect = {"raise": "lower", "lower": "raise"}[yaw_damping_effect]',
    "ex8": "best_conicity = next(c for c in conicities if c != best_conicity)",
}
UNANSWERED = {"ex2"}  # the stub left as released: `n_dof_seven_cars = None`


# --- the source itself (fast) -------------------------------------------------------


def test_source_is_an_nbgrader_assignment():
    ids = [_meta(c)["grade_id"] for c in SOURCE_NB.cells if _meta(c)]
    assert len(ids) == len(set(ids)), "grade ids must be unique"
    assert set(ANSWER_CELLS) == {f"{e}_answer" for e in ANSWER_NAMES}
    assert set(CHECK_CELLS) == {f"{e}_check" for e in ANSWER_NAMES}, "one check cell per answer cell"
    names = list(ANSWER_NAMES.values())
    assert len(set(names)) == len(names) and "answer" not in names, "each exercise has its own answer name"
    for gid, cell in CHECK_CELLS.items():
        name = ANSWER_NAMES[gid.removesuffix("_check")]
        visible, hidden = cell.source.split(make.BEGIN_HIDDEN)
        assert "rs.exercises.check_" in visible and name in visible, cell.source
        assert "assert_correct" in hidden and make.END_HIDDEN in hidden, cell.source
        assert _meta(cell)["points"] > 0 and _meta(cell)["locked"]
    for cell in ANSWER_CELLS.values():
        assert _solution_region(cell.source), cell.source


def test_solutions_notebook_is_generated_from_the_source():
    committed = nbformat.read(make.SOLUTIONS, as_version=4)
    assert make.cell_sources(committed) == make.cell_sources(make.solutions_notebook(SOURCE_NB)), (
        "course/solutions/07_exercises_solutions.ipynb is out of step: run `python course/make_notebooks.py`"
    )
    text = json.dumps([c.source for c in committed.cells])
    assert "BEGIN SOLUTION" not in text and "HIDDEN TESTS" not in text and "= None  # your value" not in text
    assert not any(c.get("outputs") for c in committed.cells if c.cell_type == "code")


def test_solutions_are_not_in_the_students_tree():
    assert not (ROOT / "notebooks" / "07_exercises_solutions.ipynb").exists()
    post_build = (ROOT / "binder" / "postBuild").read_text()
    assert re.search(r"^rm -rf course$", post_build, re.M), "binder/postBuild must remove the instructor's tree"


# --- nbgrader end to end (slow) -------------------------------------------------------


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    course_dir = make.copy_course(tmp_path_factory.mktemp("grading") / "course")
    t0 = time.perf_counter()
    release = make.generate_release(course_dir)
    seconds = time.perf_counter() - t0
    print(f"\nnbgrader generate_assignment: {seconds:.1f} s")
    return {"dir": course_dir, "release": release, "generate_s": seconds}


def _lines_outside_solutions(nb) -> set[str]:
    out = set()
    for cell in nb.cells:
        lines = make._without_region(cell.source.split("\n"), make.BEGIN_SOLUTION, make.END_SOLUTION)
        out |= {line.strip() for line in make._without_region(lines, make.BEGIN_HIDDEN, make.END_HIDDEN)}
    return out


@pytest.mark.slow
def test_release_holds_no_solution_text(course):
    release = nbformat.read(course["release"], as_version=4)
    text = "\n".join(c.source for c in release.cells)
    released_lines = {line.strip() for line in text.split("\n")}
    shared = _lines_outside_solutions(SOURCE_NB)  # lines the task text or the stubs also have
    for gid, cell in ANSWER_CELLS.items():
        secret = [line.strip() for line in _solution_region(cell.source)]
        leaked = [line for line in secret if line and line not in shared and line in released_lines]
        assert not leaked, f"{gid}: solution lines in the release: {leaked}"
    for gid, cell in CHECK_CELLS.items():
        hidden = cell.source.split(make.BEGIN_HIDDEN)[1].split(make.END_HIDDEN)[0]
        for line in filter(None, (h.strip() for h in hidden.split("\n"))):
            assert line not in released_lines, f"{gid}: hidden test line in the release: {line}"
    for marker in ("BEGIN SOLUTION", "END SOLUTION", "HIDDEN TESTS", "assert_correct", "NotImplementedError"):
        assert marker not in text
    for name in ANSWER_NAMES.values():  # the stub the student fills in, and the check that reads it
        assert f"{name} = None" in text and f"({name}))" in text


@pytest.mark.slow
def test_committed_student_notebook_is_the_release(course):
    release = nbformat.read(course["release"], as_version=4)
    committed = nbformat.read(make.STUDENT, as_version=4)
    assert make.cell_sources(committed) == make.cell_sources(release), (
        "notebooks/07_exercises.ipynb is out of step with course/source: run `python course/make_notebooks.py`"
    )


def _submission(release_path: Path, wrong: dict[str, str], unanswered: set[str]):
    """The release with each answer cell's stub replaced by the source's solution code (plus a wrong line)."""
    nb = nbformat.read(release_path, as_version=4)
    stub = "# your work here: replace None above with your value"
    for cell in nb.cells:
        gid = _meta(cell).get("grade_id", "")
        if gid not in ANSWER_CELLS:
            continue
        exercise = gid.removesuffix("_answer")
        assert stub in cell.source, cell.source
        if exercise in unanswered:
            continue
        code = "\n".join(_solution_region(ANSWER_CELLS[gid].source))
        if exercise in wrong:
            code += "\n" + wrong[exercise]
        cell.source = cell.source.replace(stub, code)
    return nb


def _scores(course_dir: Path, student: str) -> dict[str, tuple[float, float]]:
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course_dir / 'gradebook.db'}", course_id="railstab") as gb:
        notebook = gb.find_submission_notebook("07_exercises", make.ASSIGNMENT, student)
        return {g.cell.name: (g.score, g.max_score) for g in notebook.grades}


@pytest.mark.slow
def test_autograde_full_marks_and_zero_for_wrong_answers(course):
    course_dir = course["dir"]
    students = {"ada": ({}, set()), "ben": (WRONG, UNANSWERED)}
    for student, (wrong, unanswered) in students.items():
        target = course_dir / "submitted" / student / make.ASSIGNMENT / make.NOTEBOOK
        target.parent.mkdir(parents=True)
        nbformat.write(_submission(course["release"], wrong, unanswered), target)
    t0 = time.perf_counter()
    make.run_nbgrader(["autograde", make.ASSIGNMENT, "--force"], cwd=course_dir)
    print(f"\nnbgrader autograde (2 submissions): {time.perf_counter() - t0:.1f} s")

    points = {gid: float(_meta(c)["points"]) for gid, c in CHECK_CELLS.items()}
    ada = _scores(course_dir, "ada")
    assert set(ada) == set(points)
    for gid, (score, max_score) in ada.items():
        assert max_score == points[gid] and score == max_score, f"ada, {gid}: {score}/{max_score}"
    assert sum(s for s, _ in ada.values()) == sum(points.values())

    ben = _scores(course_dir, "ben")
    zero = {f"{e}_check" for e in set(WRONG) | UNANSWERED}
    for gid, (score, max_score) in ben.items():
        expected = 0.0 if gid in zero else points[gid]
        assert score == expected, f"ben, {gid}: {score}/{max_score}, expected {expected}"
    # the wrong answers were graded by the checks, not by an error of the notebook
    autograded = nbformat.read(course_dir / "autograded" / "ben" / make.ASSIGNMENT / make.NOTEBOOK, as_version=4)
    for cell in autograded.cells:
        gid = _meta(cell).get("grade_id", "")
        errors = [o for o in cell.get("outputs", []) if o.get("output_type") == "error"]
        if gid in zero:
            assert errors and errors[0]["ename"] == "AssertionError", (gid, errors)
            shown = "".join(o.get("data", {}).get("text/plain", "") for o in cell.outputs)
            assert ("not yet" if gid.removesuffix("_check") in WRONG else "not answered") in shown
        else:
            assert not errors, (gid, errors)
