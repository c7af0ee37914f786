"""The course site: every notebook rendered with its outputs, no error, no broken link, alt text on every figure.

The build (slow) executes no notebook of its own: it takes the notebooks that
``tests/test_notebooks.py::test_notebook_runs`` executed in this session
(``tests/notebook_execution.py``; those not yet run are run now), stages them
with the docs (``docs/site/build.py``) and runs Sphinx with myst-nb's
execution off. The site lands in ``artifacts/site/html/`` (open
``index.html``). The fast tests check what the build reads: the glossary in
step with ``docs/_terms/``, the course map, the legend and the ``docs`` extra.
"""

from __future__ import annotations

import re
import sys
import time
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest
from notebook_execution import EXECUTED_DIR, NOTEBOOK_DIR, REPO, SITE_ROOT, build, executed

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
COURSE = sorted(NOTEBOOK_DIR.glob("0[0-68]_*.ipynb"))


# --- fast: what the build reads ---------------------------------------------


def test_glossary_is_in_step_with_the_term_lists():
    assert (REPO / "docs" / "glossary.md").read_text(encoding="utf-8") == build.glossary_text(), (
        "docs/glossary.md is out of step with docs/_terms/*.md: run `python docs/site/build.py --write-glossary`"
    )


def test_course_map_has_every_notebook_with_goals_prerequisites_and_time():
    entries = {e["stem"]: e for e in build.course_entries()}
    assert list(entries) == [p.stem for p in NOTEBOOKS]
    for path in COURSE:
        e = entries[path.stem]
        assert e["goals"], f"{path.name}: no numbered learning goals found in the opening cell"
        assert e["prerequisites"] and e["time"], f"{path.name}: prerequisites or time missing (docs/site/course.toml)"
    text = build.course_map_markdown()
    assert "## Legend" in text and all(f"notebooks/{p.stem}.ipynb" in text for p in NOTEBOOKS)


def test_learning_goals_are_read_from_the_opening_cell():
    text = "# 99 — T\n\n**Learning goals.** After this notebook you can\n\n1. do a;\n2. do b,\n   and c.\n\nMore.\n"
    assert build.learning_goals(text) == ["do a;", "do b, and c."]
    assert build._paragraph_after("**Time.** 30 min\n\nx", "Time") == "30 min"


def test_legend_states_the_one_style_of_each_body():
    from railstab.plotting.style import BODY_STYLE

    legend = build.legend_markdown()
    for style in BODY_STYLE.values():
        assert style.name in legend and style.color in legend


def test_every_docs_page_is_on_the_site():
    pages = build.doc_pages()
    assert sorted(pages) == sorted(p.stem for p in (REPO / "docs").glob("*.md"))
    assert pages[:3] == ["notation", "glossary", "bibliography"]


def test_docs_extra_holds_what_the_site_build_imports():
    extras = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]["optional-dependencies"]

    def names(extra):
        return {re.split(r"[<>=!~;\[ ]", r, maxsplit=1)[0].lower() for r in extras[extra]}

    needed = {"sphinx", "myst-nb", "sphinx-book-theme", "jupyter-server-mathjax", "nbclient", "nbformat", "ipykernel"}
    assert needed <= names("docs")
    assert needed <= names("test"), "the CI installs only the test extra and builds the site in this test"


def test_links_to_repository_files_are_found_for_staging():
    docs = REPO / "docs"
    text = "[model](model.md) [readme](../README.md#two-commands) [web](https://x.org/a.md) [gone](nothere.md) [#](#a)"
    assert build._linked_files(text, docs) == {(docs / "model.md").resolve(), (REPO / "README.md").resolve()}


def test_alt_text_reaches_the_images_of_html_outputs():
    import nbformat

    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("HTML(anim.to_jshtml())", metadata={"mystnb": {"image": {"alt": 'a "mode"'}}})
    out = nbformat.v4.new_output("display_data", data={"text/html": '<div><img id="f"><img alt="kept" src="x"></div>'})
    cell.outputs = [out]
    nb.cells = [cell]
    build.add_alt_to_html_outputs(nb)
    assert out["data"]["text/html"] == '<div><img alt="a &quot;mode&quot;" id="f"><img alt="kept" src="x"></div>'


# --- slow: the build and its pages ---------------------------------------------


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.ids: set[str] = set()
        self.links: list[str] = []
        self.images: list[dict[str, str | None]] = []
        self.classes: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for key in ("id", "name"):
            if a.get(key):
                self.ids.add(a[key])
        self.classes.append(a.get("class") or "")
        if tag in ("a", "link") and a.get("href"):
            self.links.append(a["href"])
        if tag in ("img", "script", "iframe") and a.get("src"):
            self.links.append(a["src"])
        if tag == "img":
            self.images.append(a)


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


@pytest.fixture(scope="module")
def site(record_testsuite_property):
    """The built site (artifacts/site/html), from this session's executed notebooks."""
    if sys.version_info < (3, 11):  # pragma: no cover
        pytest.skip("the site's theme (sphinx-book-theme 1.4) needs Python 3.11 or newer")
    pytest.importorskip("myst_nb", reason='the site needs the docs tools: pip install ".[test]" on Python 3.11+')
    for path in NOTEBOOKS:
        executed(path)
    t0 = time.perf_counter()
    staged = build.stage(SITE_ROOT / "source", EXECUTED_DIR)
    out = SITE_ROOT / "html"
    warnings = SITE_ROOT / "warnings.txt"
    status = build.sphinx_build(staged, out, warnings_file=warnings)
    record_testsuite_property("site_build_seconds", round(time.perf_counter() - t0, 1))
    assert status == 0, f"sphinx failed ({status}): {warnings.read_text(encoding='utf-8')[:3000]}"
    return out, warnings


@pytest.mark.slow
def test_site_builds_without_warnings(site):
    _, warnings = site
    text = warnings.read_text(encoding="utf-8").strip()
    assert not text, f"Sphinx warned:\n{text[:3000]}"


@pytest.mark.slow
def test_every_notebook_is_rendered_with_its_outputs_and_no_error(site):
    out, _ = site
    for path in NOTEBOOKS:
        html_path = out / "notebooks" / f"{path.stem}.html"
        assert html_path.is_file(), f"{path.name} is not on the site"
        page = _parse(html_path)
        outputs = sum("cell_output" in c for c in page.classes)
        assert outputs, f"{path.name}: the page shows no outputs"
        errors = [c for c in page.classes if "traceback" in c or re.search(r"\boutput error\b", c)]
        assert not errors, f"{path.name}: error output on the page ({errors[:3]})"
    for page in ("index", "course-map", "docs/notation", "docs/glossary", "docs/bibliography", "docs/model"):
        assert (out / f"{page}.html").is_file(), f"{page} is not on the site"


@pytest.mark.slow
def test_every_internal_link_resolves(site):
    out, _ = site
    pages = {p: _parse(p) for p in out.rglob("*.html") if "_static" not in p.parts}
    broken = []
    for page_path, page in pages.items():
        for link in page.links:
            parts = urlsplit(link)
            if parts.scheme or link.startswith("//"):
                continue
            target = (page_path.parent / unquote(parts.path)).resolve() if parts.path else page_path
            if target.is_dir():
                target = target / "index.html"
            if out.resolve() not in target.parents or not target.is_file():
                broken.append(f"{page_path.relative_to(out)}: {link}")
                continue
            if parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    broken.append(f"{page_path.relative_to(out)}: {link} (no such anchor)")
    assert not broken, f"{len(broken)} broken internal links:\n" + "\n".join(broken[:40])


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_executed_figure_cell_has_alt_metadata(path: Path):
    """A code cell whose executed output shows an image carries alt text (tests/test_notebook_numbers.py)."""
    from test_notebook_numbers import missing_alt

    nb, _ = executed(path)
    missing = missing_alt(nb)
    assert not missing, f"{path.name}: executed code cells {missing} show an image without alt text"


@pytest.mark.slow
def test_every_figure_has_alt_text(site):
    out, _ = site
    missing = []
    for page_path in sorted(out.rglob("*.html")):
        for img in _parse(page_path).images:
            alt, src = (img.get("alt") or "").strip(), img.get("src") or ""
            # docutils writes the image's URI as alt when none is given
            if not alt or alt == src or re.fullmatch(r"\S+\.(png|svg|jpe?g|gif)", alt):
                missing.append(f"{page_path.relative_to(out)}: <img src={src[:60]!r} alt={alt[:60]!r}>")
    assert not missing, f"{len(missing)} images without alt text:\n" + "\n".join(missing[:40])


@pytest.mark.slow
def test_formulas_need_no_network(site):
    """MathJax is served from the site (_static/mathjax), so the formulas of
    the notation page and of the notebooks render offline; no page loads
    MathJax from another host.  (A page with widget outputs still names
    the widget manager's CDN: widgets need a kernel and are not shown on
    the site, README "The course site".)"""
    out, _ = site
    assert (out / "_static" / "mathjax" / "MathJax.js").is_file()
    assert (out / "_static" / "mathjax" / "fonts" / "HTML-CSS").is_dir()
    with_math = 0
    for path in out.rglob("*.html"):
        page = _parse(path)
        scripts = [s for s in page.links if s.endswith(".js") or ".js?" in s]
        remote = [s for s in scripts if s.startswith(("http:", "https:", "//"))]
        assert not [s for s in remote if "mathjax" in s.lower()], path
        if any("math" in c.split() for c in page.classes):
            with_math += 1
            assert any("_static/mathjax/MathJax.js" in s for s in scripts), path
    assert with_math >= 5  # the notation page, the primer and the lessons use formulas
