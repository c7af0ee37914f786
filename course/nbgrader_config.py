"""nbgrader configuration of the railstab course.

Run nbgrader from this directory (``cd course``): the source notebooks are in
``source/<assignment>/``; ``nbgrader generate_assignment exercises`` writes the
student version to ``release/exercises/``, ``nbgrader autograde exercises``
grades ``submitted/<student>/exercises/``.  ``python make_notebooks.py``
regenerates the two notebooks that are committed from the source
(``notebooks/07_exercises.ipynb`` and ``solutions/07_exercises_solutions.ipynb``).
"""

import os

c = get_config()  # noqa: F821 (nbgrader's config loader defines it)

c.CourseDirectory.root = os.path.dirname(os.path.abspath(__file__))
c.CourseDirectory.course_id = "railstab"

# The student's answer cell keeps its first line, `<answer name> = None  # your value, <unit>`, which stands
# outside the solution region; the region itself becomes this comment.  Run All then gives no error output
# (no `raise NotImplementedError()`), and each check cell says "not answered yet".
c.ClearSolutions.code_stub = {"python": "# your work here: replace None above with your value"}

# A ten-car critical speed takes well under a second; the solutions' plots and sweeps a few seconds.
c.Execute.timeout = 300
