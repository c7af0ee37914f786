"""Sphinx configuration of the course site (built by docs/site/build.py, which stages the sources)."""

import shutil
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from railstab.version import __version__  # noqa: E402

project = "railstab"
author = "railstab developers"
copyright = "railstab developers, MIT licence"
version = release = __version__

extensions = ["myst_nb"]
# the staged tree (docs/site/build.py): index, course map, docs/, notebooks/
exclude_patterns = ["_build", "**/.ipynb_checkpoints", "docs/_terms/**"]
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}

# the notebooks arrive executed (once per build, by build.py); Sphinx never runs them
nb_execution_mode = "off"
nb_execution_raise_on_error = True
# a notebook output that failed is a build failure, not a page with a traceback
nb_output_stderr = "show"
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist", "substitution"]
myst_heading_anchors = 3
myst_dmath_double_inline = True

html_theme = "sphinx_book_theme"
html_title = f"railstab {__version__}: a course in railway hunting stability"
html_theme_options = {
    "show_toc_level": 2,
    "use_download_button": True,
    "home_page_in_toc": True,
}
html_last_updated_fmt = ""
html_static_path: list[str] = []
# the download button offers each page's source (a notebook with its outputs)
html_copy_source = True

# MathJax from the site itself, not from a CDN: a reader offline (a lecture
# room, a laptop on a train) sees formulas, not LaTeX source.  MathJax 2.7
# with its fonts comes with the jupyter-server-mathjax package (docs extra);
# it is copied to _static/mathjax when the build finishes.
try:
    import jupyter_server_mathjax

    MATHJAX = Path(jupyter_server_mathjax.__file__).resolve().parent / "static"
except ImportError:  # pragma: no cover - the docs extra installs it
    MATHJAX = None
if MATHJAX is not None and (MATHJAX / "MathJax.js").is_file():
    mathjax_path = "mathjax/MathJax.js?config=TeX-AMS-MML_HTMLorMML-full"
    # MyST's MathJax 3 options (window.MathJax = {options: ...}) would be
    # taken by MathJax 2 for its whole configuration
    myst_update_mathjax = False
    # the package carries the STIX web fonts only (not MathJax's TeX fonts)
    mathjax2_config = {
        "HTML-CSS": {"availableFonts": [], "preferredFont": None, "webFont": "STIX-Web", "imageFont": None}
    }


def _copy_mathjax(app, exception) -> None:
    if exception is None and MATHJAX is not None and app.builder.format == "html":
        shutil.copytree(MATHJAX, Path(app.outdir) / "_static" / "mathjax", dirs_exist_ok=True)


def setup(app):
    app.connect("build-finished", _copy_mathjax)
