"""The graded exercises as an nbgrader assignment (``course/``): the instructor's cycle, end to end.

Fast: the source's structure, the committed notebooks in step with it, the static reading of answers
(:mod:`railstab.answers`), the formula sandbox and the per-student variants.  Slow (nbgrader): in a
temporary copy of the course tree, a roster of three is imported, the assignment released (its key
frozen), three submissions collected from an LMS download with ``zip_collect`` (the solutions, a blank
notebook, a partly wrong one that is also late), autograded from their text, graded by hand, given
feedback and exported, with a misspelt student refused and a resubmission regraded.
"""

from __future__ import annotations

import csv
import json
import math
import time
import zipfile
from pathlib import Path

import nbformat
import pytest

import railstab.exercises as ex
import railstab.grading as grading
from railstab.answers import formula_problems, literal_value, read_answers
from railstab.version import __version__

pytest.importorskip("nbgrader")

from grading_helpers import (  # noqa: E402
    ANSWER_CELLS,
    CHECK_CELLS,
    MANUAL_CELLS,
    MANUAL_POINTS,
    PARTLY_WRONG_EXERCISES,
    POINTS,
    ROOT,
    SOURCE_NB,
    code_cells,
    function_source,
    honest_cells,
    honest_values,
    make,
    meta,
    partly_wrong_cells,
    submission,
)

# --- the source itself (fast) -------------------------------------------------------


def test_source_is_an_nbgrader_assignment():
    ids = [meta(c)["grade_id"] for c in SOURCE_NB.cells if meta(c)]
    assert len(ids) == len(set(ids)), "grade ids must be unique"
    exercises = set(ex.FORMULAS) | set(ex.LITERALS)
    assert set(ANSWER_CELLS) == {f"{e}_answer" for e in exercises}
    assert set(CHECK_CELLS) == {f"{e}_check" for e in exercises}, "one check cell per answer cell"
    assert sum(POINTS.values()) == 19, "the autograded points of issue 12 (★ = 1 ... ★★★ = 3)"
    assert set(MANUAL_CELLS) == {"ex2_reasoning", "ex6_reason", "ex7a_derivation", "ex8_explanation"}
    assert sum(MANUAL_POINTS.values()) == 5
    for cell in CHECK_CELLS.values():
        assert make.BEGIN_HIDDEN not in cell.source, "no hidden tests: the grade is decided outside the notebook"
        assert "rs.exercises." in cell.source and meta(cell)["locked"]
    for exercise, (name, args) in ex.FORMULAS.items():
        assert f"def {name}({', '.join(args)}):" in ANSWER_CELLS[f"{exercise}_answer"].source
        assert not formula_problems(function_source(exercise), name), "the solution must pass the screen"
    for exercise, name in ex.LITERALS.items():
        assert f"{name} = None" in ANSWER_CELLS[f"{exercise}_answer"].source


def test_solutions_notebook_is_generated_from_the_source():
    committed = nbformat.read(make.SOLUTIONS, as_version=4)
    assert make.cell_sources(committed) == make.cell_sources(make.solutions_notebook(SOURCE_NB)), (
        "course/solutions/07_exercises_solutions.ipynb is out of step: run `python course/make_notebooks.py`"
    )
    text = json.dumps([c.source for c in committed.cells])
    assert "BEGIN SOLUTION" not in text and "= None  # graded" not in text
    assert not any(c.get("outputs") for c in committed.cells if c.cell_type == "code")


def test_solutions_and_keys_are_not_in_the_students_tree_or_the_package():
    assert not (ROOT / "notebooks" / "07_exercises_solutions.ipynb").exists()
    post_build = (ROOT / "binder" / "postBuild").read_text()
    assert "rm -rf course" in post_build, "binder/postBuild must remove the instructor's tree"
    # the package is railstab* only (pyproject), and nothing in it holds a solution or a key
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert 'include = ["railstab*"]' in pyproject
    assert not list((ROOT / "railstab").rglob("*.ipynb")) and not list((ROOT / "railstab").rglob("*.json"))
    ignored = (ROOT / ".gitignore").read_text().split("\n")
    for path in ("gradebook.db", "submitted/", "autograded/", "feedback/", "grades.csv", "release/", "keys/"):
        assert any(path in line for line in ignored), f".gitignore must cover course/{path}"


# --- reading answers without running them (fast) -------------------------------------------


def test_literals_are_read_and_expressions_are_not():
    cells = [
        "x = 3.1\ny = 'raise'\nz = -2e5 * 3\nw = math.sqrt(2.0)",
        "v = result.speed_kmh",
        "%matplotlib inline\nu = 1.0",
        "x = 4.2  # the last binding counts",
        "not python (",
    ]
    found = read_answers(cells, ["x", "y", "z", "w", "v", "u", "missing"])
    assert found["x"].value == 4.2 and found["x"].cell == 3
    assert found["y"].value == "raise" and found["z"].value == -6e5 and found["w"].value == math.sqrt(2.0)
    assert found["v"].kind == "expression" and found["u"].value == 1.0 and found["missing"].kind == "missing"
    # built to break the reader: skipped or refused, never an error of the grader
    deep = read_answers(["x = " + "-" * 100000 + "1", "y = " + "(" * 5000 + "1" + ")" * 5000], ["x", "y"])
    assert deep["x"].kind in ("expression", "missing") and deep["y"].kind in ("expression", "missing", "literal")


@pytest.mark.parametrize(
    "text",
    ["float('nan')", "Always()", "10 ** 10 ** 10", "'x' * 10**7", "__import__('os')", "[i for i in range(3)]"],
)
def test_what_is_not_a_literal(text):
    import ast

    from railstab.answers import NotALiteral

    with pytest.raises(NotALiteral):
        literal_value(ast.parse(text, mode="eval").body)


@pytest.mark.parametrize(
    "body, problem",
    [
        ("return rs.closed_forms.klingel_frequency(p, V_kmh)", "defined outside"),
        ("import railstab\n    return 1.0", "import `math` only"),
        ("return ().__class__.__base__", "`_`"),
        ("return open('keys.json').read()", "defined outside"),
        ("return eval('1')", "defined outside"),
        ("while True:\n        pass", "While"),
        ("return (lambda: 1.0)()", "Lambda"),
    ],
)
def test_the_formula_screen_names_what_it_refuses(body, problem):
    source = f"def f(V_kmh):\n    {body}"
    problems = formula_problems(source, "f")
    assert problems and any(problem in p for p in problems), problems


def test_a_formula_runs_isolated_at_the_graders_sets():
    source = "def f(x, y):\n    import math\n    return math.sqrt(x) + np.sqrt(y) + abs(-1)"
    out = grading.run_formula(source, "f", [{"x": 4.0, "y": 9.0}, {"x": -1.0, "y": 1.0}])
    assert out[0] == {"value": 6.0} and "error" in out[1]
    # the child has no site-packages, no environment and a fresh directory
    probe = "def f(x):\n    return float(len(range(int(x))))"
    assert grading.run_formula(probe, "f", [{"x": 3}]) == [{"value": 3.0}]
    with pytest.raises(ValueError):
        grading.run_formula("def f(x):\n    import os\n    return 1.0", "f", [{"x": 1}])


def test_variants_follow_the_id_and_differ():
    a, b = ex.variant("ada"), ex.variant("ada")
    assert a == b and a.student_id == "ada" and not a.placeholder
    ids = [f"s{i}" for i in range(40)]
    variants = {ex.variant(i) for i in ids}
    assert len({(v.n_cars, v.factor, v.conicities) for v in variants}) > 30
    for v in variants:
        assert v.n_cars != 10 and v.factor != 1.5 and 0.035 not in v.conicities, "never the practice values"
        assert len(v.conicities) == 5
    assert ex.variant(None).placeholder  # outside JupyterHub, before an id is typed
    assert ex.variant("ada", course="other") != ex.variant("ada")
    with pytest.raises(ValueError, match="student_id"):
        ex.variant("  ")


def test_exercise_6_takes_a_direction_word_only_and_names_a_wrong_kind():
    for value, hint in [(338.4, "a_speed"), (25.7, "a_difference"), (1.5, "a_factor"), (1, "a_number")]:
        result = ex.graded_form("ex6", value)
        assert not result.correct and result.hints == (hint,), (value, result)
    assert ex.graded_form("ex6", "raise").correct and ex.graded_form("ex6", "Lower").correct
    assert not ex.graded_form("ex6", "+").correct


# --- nbgrader end to end (slow) -------------------------------------------------------

ROSTER = ("ada", "ben", "cy")
DUE = "2027-03-01 12:00:00 UTC"


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    course_dir = make.copy_course(tmp_path_factory.mktemp("grading") / "course")
    roster = course_dir / "roster.csv"
    roster.write_text("id,first_name,last_name,email\n" + "".join(f"{s},{s.title()},Student,\n" for s in ROSTER))
    make.run_nbgrader(["db", "student", "import", str(roster)], cwd=course_dir)
    make.run_nbgrader(["db", "assignment", "add", make.ASSIGNMENT, f"--duedate={DUE}"], cwd=course_dir)
    t0 = time.perf_counter()
    make.run_nbgrader(["db", "assignment", "list"], cwd=course_dir)
    bare = time.perf_counter() - t0  # nbgrader's own start, the baseline of the timings in this (noisy) run
    t0 = time.perf_counter()
    release = make.generate_release(course_dir)
    seconds = time.perf_counter() - t0
    print(f"\nnbgrader db assignment list (bare start): {bare:.1f} s")
    print(f"nbgrader generate_assignment (freezing the key): {seconds:.1f} s = {seconds / bare:.1f} x bare")
    return {"dir": course_dir, "release": release, "generate_s": seconds, "bare_s": bare}


@pytest.mark.slow
def test_release_holds_no_solution_text_and_the_key_is_frozen_outside_it(course):
    release = nbformat.read(course["release"], as_version=4)
    text = "\n".join(c.source for c in release.cells)
    for marker in ("BEGIN SOLUTION", "END SOLUTION", "HIDDEN TESTS", "9 * n + 8", "7 * (n + 1)", "math.sqrt(r_0"):
        assert marker not in text, marker
    key_file = course["dir"] / "keys" / "exercises.json"
    keys = json.loads(key_file.read_text())
    assert keys["railstab_version"] == __version__
    assert set(keys["formulas"]) == set(ex.FORMULAS) and len(keys["secret"]) >= 32
    assert "commit" in keys and keys["created"]
    assert not any((course["dir"] / "release").rglob("*.json")), "no key in the release"
    assert (key_file.stat().st_mode & 0o077) == 0, "the key file is the instructor's only"
    # the semester pin: generating again keeps the frozen key
    make.generate_release(course["dir"])
    assert json.loads(key_file.read_text())["created"] == keys["created"]


@pytest.mark.slow
def test_committed_student_notebook_is_the_release(course):
    release = nbformat.read(course["release"], as_version=4)
    committed = nbformat.read(make.STUDENT, as_version=4)
    assert make.cell_sources(committed) == make.cell_sources(release), (
        "notebooks/07_exercises.ipynb is out of step with course/source: run `python course/make_notebooks.py`"
    )


def _scores(course_dir: Path, student: str) -> dict[str, tuple[float | None, float]]:
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course_dir / 'gradebook.db'}", course_id="railstab") as gb:
        notebook = gb.find_submission_notebook("07_exercises", make.ASSIGNMENT, student)
        # None: waits for a manual grade
        return {g.cell.name: (None if g.needs_manual_grade else g.score, g.max_score) for g in notebook.grades}


def _lms_download(course_dir: Path, files: dict[str, nbformat.NotebookNode]) -> None:
    """An LMS download: one zip of `<id>_<timestamp>_07_exercises.ipynb` files."""
    archive = course_dir / "downloaded" / make.ASSIGNMENT / "archive"
    archive.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(archive / f"download-{len(list(archive.iterdir()))}.zip", "w") as zf:
        for name, nb in files.items():
            zf.writestr(name, nbformat.writes(nb))


@pytest.mark.slow
def test_lifecycle_on_a_roster_of_three(course):
    course_dir, release = course["dir"], course["release"]
    cy = submission(release, partly_wrong_cells("cy"))
    cy.cells = [c for c in cy.cells if meta(c).get("grade_id") != "ex8_check"]  # deleted: put back, graded
    files = {
        "ada_20270301T100000_07_exercises.ipynb": submission(release, honest_cells("ada"), written=True),
        "ben_20270301T110000_07_exercises.ipynb": submission(release, {"setup_id": 'STUDENT_ID = "ben"'}),
        "cy_20270302T090000_07_exercises.ipynb": cy,  # a day late
        "adaa_20270301T100000_07_exercises.ipynb": submission(release, honest_cells("adaa")),  # misspelt
    }
    _lms_download(course_dir, files)
    make.run_nbgrader(["zip_collect", make.ASSIGNMENT, "--force"], cwd=course_dir)
    for student in (*ROSTER, "adaa"):
        assert (course_dir / "submitted" / student / make.ASSIGNMENT / make.NOTEBOOK).exists(), student

    seconds = {}
    for student in ROSTER:
        t0 = time.perf_counter()
        make.run_nbgrader(["autograde", make.ASSIGNMENT, f"--student={student}", "--force"], cwd=course_dir)
        seconds[student] = time.perf_counter() - t0
    bare = course["bare_s"]
    print("\nnbgrader autograde per submission: " + ", ".join(f"{s} {t:.1f} s" for s, t in seconds.items()))
    print("  = " + ", ".join(f"{t / bare:.1f}" for t in seconds.values()) + " x a bare nbgrader command")
    with pytest.raises(RuntimeError, match="No student with ID 'adaa'"):
        make.run_nbgrader(["autograde", make.ASSIGNMENT, "--student=adaa", "--force"], cwd=course_dir)

    auto = {f"{e}_check" for e in [*ex.FORMULAS, *ex.LITERALS]}
    ada, ben, cy = (_scores(course_dir, s) for s in ROSTER)
    assert cy["ex8_check"] == (3.0, 3.0), "a deleted check cell is put back (add_missing_cells) and graded"
    assert {g: ada[g] for g in auto} == {g: (POINTS[g], POINTS[g]) for g in auto}, "the solutions: full marks"
    assert all(ada[g][0] is None for g in MANUAL_POINTS), f"written answers wait for the instructor: {ada}"
    assert all(ben[g][0] == 0 for g in ben), "blank: zero, written answers included (unchanged checksum)"
    for gid in auto:
        right = gid.removesuffix("_check") not in PARTLY_WRONG_EXERCISES
        assert cy[gid][0] == (POINTS[gid] if right else 0.0), f"cy, {gid}: {cy[gid]}"
    assert sum(cy[g][0] for g in auto) == 11

    # feedback holds the hints, never the key, the secret or the grading code
    autograded = nbformat.read(course_dir / "autograded" / "cy" / make.ASSIGNMENT / make.NOTEBOOK, as_version=4)
    shown = {meta(c)["grade_id"]: json.dumps(c.outputs) for c in autograded.cells if meta(c).get("grade_id") in auto}
    assert "m/s" in shown["ex1_check"] or "3.6" in shown["ex1_check"], shown["ex1_check"]  # the mistake named
    assert "both wheels" in shown["ex7b_check"], shown["ex7b_check"]
    make.run_nbgrader(["generate_feedback", make.ASSIGNMENT, "--force"], cwd=course_dir)
    keys = json.loads((course_dir / "keys" / "exercises.json").read_text())
    v = ex.variant("cy")
    for student in ("ben", "cy"):
        html = next((course_dir / "feedback" / student / make.ASSIGNMENT).glob("*.html")).read_text()
        assert keys["secret"] not in html and "railstab.grading" not in html and "compute_keys" not in html
        assert "not answered" in html or "not yet" in html or "❌" in html
    html = next((course_dir / "feedback" / "cy" / make.ASSIGNMENT).glob("*.html")).read_text()
    cy_key = keys["n_cars"][str(v.n_cars)]["speed_kmh"]
    for shown_key in (f"{cy_key:.1f}", f"{cy_key:.2f}", f"{cy_key:.4g}"):
        assert shown_key not in html, "cy's feedback shows the key of exercise 4"

    # export: the ungraded written answers are visible, and the late one is flagged
    make.run_nbgrader(["export"], cwd=course_dir)
    rows = {r["student_id"]: r for r in csv.DictReader((course_dir / "grades.csv").open())}
    assert rows["ada"]["needs_manual_grade"] == "yes" and rows["ben"]["needs_manual_grade"] == "no"
    assert float(rows["ada"]["raw_score"]) == 19.0 and float(rows["cy"]["raw_score"]) == 11.0
    assert float(rows["ada"]["max_score"]) == 24.0
    assert rows["ada"]["seconds_late"] == "0" and float(rows["cy"]["seconds_late"]) == 21 * 3600  # 21 h late

    # manual grading (the formgrader's save sets manual_score and clears needs_manual_grade; here the same)
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course_dir / 'gradebook.db'}", course_id="railstab") as gb:
        for gid, points in MANUAL_POINTS.items():
            grade = gb.find_grade(gid, "07_exercises", make.ASSIGNMENT, "ada")
            grade.manual_score = points
            grade.needs_manual_grade = False
        gb.db.commit()
    make.run_nbgrader(["export"], cwd=course_dir)
    rows = {r["student_id"]: r for r in csv.DictReader((course_dir / "grades.csv").open())}
    assert rows["ada"]["needs_manual_grade"] == "no" and float(rows["ada"]["score"]) == 24.0

    # a resubmission replaces the first one only with --force, and is regraded
    again = submission(release, honest_cells("ben"))
    _lms_download(course_dir, {"ben_20270301T115000_07_exercises.ipynb": again})
    make.run_nbgrader(["zip_collect", make.ASSIGNMENT, "--force"], cwd=course_dir)
    make.run_nbgrader(["autograde", make.ASSIGNMENT, "--student=ben", "--force"], cwd=course_dir)
    ben = _scores(course_dir, "ben")
    assert sum(ben[g][0] for g in auto) == 19


@pytest.mark.slow
def test_the_grader_warns_when_railstab_moves_the_key(course, monkeypatch):
    keys = json.loads((course["dir"] / "keys" / "exercises.json").read_text())
    assert grading.verify_keys(keys, ["formulas"]) == []
    import subprocess
    import sys

    check = subprocess.run(
        [sys.executable, str(course["dir"] / "railstab_nbgrader.py"), "verify"], capture_output=True, text=True
    )
    assert check.returncode == 0 and "every key as frozen" in check.stdout, check.stdout + check.stderr
    moved = json.loads(json.dumps(keys))
    # a set of the pool that does not grade ada (the sets that do depend on
    # this run's course secret: moving one of them would fail her honestly)
    pool = len(keys["formulas"]["ex1"])
    unused = min(set(range(pool)) - set(grading.student_sets(keys["secret"], "ada", "ex1", pool)))
    moved["formulas"]["ex1"][unused]["value"] *= 1.01
    moved["railstab_version"] = "0.0.1"
    warnings = grading.verify_keys(moved, ["formulas"])
    assert any("0.0.1" in w for w in warnings) and any(w.startswith("ex1:") for w in warnings)
    # grading uses the frozen key, even where railstab now computes another value
    v = ex.variant("ada")
    moved["n_cars"][str(v.n_cars)]["speed_kmh"] += 30.0
    nb = submission(course["release"], honest_cells("ada"))
    graded = grading.grade_notebook(code_cells(nb), "ada", moved, moved["secret"])
    assert graded.verdicts["ex4"].fraction == 0.0 and graded.verdicts["ex1"].fraction == 1.0
    assert honest_values("ada")["ex4"] != moved["n_cars"][str(v.n_cars)]["speed_kmh"]


def _typed_answers_fit(keys, a: ex.Variant, b: ex.Variant) -> bool:
    """Would a's right typed answers (exercises 4, 5, 6, 8) all be right for b?"""
    ka, kb = keys["n_cars"][str(a.n_cars)], keys["n_cars"][str(b.n_cars)]
    speeds = {float(c): v for c, v in keys["conicities"].items()}
    best_a = max(a.conicities, key=speeds.get)
    return (
        abs(ka["speed_kmh"] - kb["speed_kmh"]) <= 1.0
        and ka["dominant_dof"] == kb["dominant_dof"]
        and keys["factors"][repr(a.factor)]["direction"] == keys["factors"][repr(b.factor)]["direction"]
        and best_a in b.conicities
        and speeds[best_a] >= max(speeds[c] for c in b.conicities) - 0.2
    )


@pytest.mark.slow
def test_two_students_answers_are_not_interchangeable(course):
    keys = json.loads((course["dir"] / "keys" / "exercises.json").read_text())
    variants = [ex.variant(f"s{i}") for i in range(60)]
    pairs = [(a, b) for i, a in enumerate(variants) for b in variants[i + 1 :]]
    fit = sum(_typed_answers_fit(keys, a, b) for a, b in pairs) / len(pairs)
    print(f"\ntyped answers of one student all right for another: {fit:.1%} of {len(pairs)} pairs")
    assert fit < 0.05
    # one swap, graded: ada's right notebook handed in as ben's
    nb = submission(course["release"], honest_cells("ada"))
    assert not _typed_answers_fit(keys, ex.variant("ada"), ex.variant("ben"))
    graded = grading.grade_notebook(code_cells(nb), "ben", keys, keys["secret"])
    assert any(graded.verdicts[e].fraction == 0 for e in ex.LITERALS)
