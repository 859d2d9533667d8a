"""Sphinx configuration of the documentation site (``make docs``).

The sources are this folder's Markdown pages, the notebooks as ``make reproduce`` executed
them (staged into ``notebooks/`` by ``stage_notebooks.py``, never executed here) and the
API reference generated from the package's numpydoc docstrings (``api.md``, stubs in
``generated/``). Two tables are generated from the package itself at every build, so they
cannot drift from the code: the algorithms (``astar_study.algorithms.TABLE``) and the
conventions' fields (``astar_study.conventions``), into ``_generated/``.
"""

from __future__ import annotations

import dataclasses
import os
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # the clone's package, also without an install

import astar_study as ast  # noqa: E402
from astar_study import algorithms, conventions  # noqa: E402

project = "astar_study"
author = "the astar_study authors"
copyright = "the astar_study authors, MIT licence"
release = version = ast.__version__

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "sphinx_copybutton",
]

exclude_patterns = ["_build", "_generated", "**.ipynb_checkpoints"]
templates_path = ["_templates"]

# --- MyST and notebooks ---------------------------------------------------------------
myst_enable_extensions = ["colon_fence"]  # no dollarmath: "$" in a text stays "$"
myst_heading_anchors = 3  # thesis_reading.md#ambiguities and the like, as on GitHub
nb_execution_mode = "off"  # the staged notebooks carry the outputs make reproduce made
nb_merge_streams = False  # keep each print beside the table it introduces

# --- API reference ---------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = False
autosummary_ignore_module_all = False  # a module page lists its __all__ (viz re-exports)
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # numpydoc's Parameters sections say the types in words
numpydoc_show_class_members = False  # the classes' Attributes sections list the fields
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# --- HTML ------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"astar_study {version}"
html_static_path = ["_static"]
html_css_files = ["site.css"]
html_theme_options = {
    "navigation_with_keys": False,
    "header_links_before_dropdown": 6,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
# The pages without sub-pages have nothing for the left sidebar: their width goes to the text.
html_sidebars = {page: [] for page in ("index", "conventions", "algorithms", "thesis_reading",
                                        "notebooks", "performance", "benchmarks",
                                        "bench_results", "cluster")}
html_show_sourcelink = False

# --- link check (make linkcheck): external addresses only with LINKCHECK_EXTERNAL=1 -------
linkcheck_ignore = [] if os.environ.get("LINKCHECK_EXTERNAL") else [r"https?://"]
linkcheck_anchors = True
linkcheck_timeout = 10
linkcheck_report_timeouts_as_broken = False  # an offline machine cannot decide those


# Links of the pages to repository files that the site shows as pages of its own: the
# pages keep the links that work on GitHub, and the site rewrites them as it reads them.
REPO_PAGES = {
    "../benchmarks/README.md": "benchmarks.md",
    "../data/results/bench.md": "bench_results.md",
}


def _site_links(app, docname, source):
    for target, page in REPO_PAGES.items():
        source[0] = source[0].replace(f"]({target})", f"]({page})")


def _module_sections(app, what, name, obj, options, lines):
    """A module docstring's numpydoc sections (``References`` over a dashed line) as
    rubrics: numpydoc leaves module docstrings alone, and docutils would make each one a
    section of the page that every member after it falls into."""
    if what != "module":
        return
    out, i = [], 0
    while i < len(lines):
        title, rule = lines[i].strip(), lines[i + 1].strip() if i + 1 < len(lines) else ""
        if title and re.fullmatch(r"-{3,}", rule) and len(rule) >= len(title):
            out += [f".. rubric:: {title}", ""]
            i += 2
        else:
            out.append(lines[i])
            i += 1
    lines[:] = out


def setup(app):
    app.connect("source-read", _site_links)
    app.connect("autodoc-process-docstring", _module_sections)


def _md_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def algorithms_table() -> str:
    """One row per algorithm of :data:`astar_study.algorithms.TABLE`."""
    rows = []
    for a in algorithms.TABLE.values():
        forced = [f"heuristic {a.heuristic}" if a.heuristic else "",
                  f"ties {a.tie_break}" if a.tie_break else "",
                  "unit priority" if a.unit_priority else ""]
        rows.append([f"`{a.name}`", a.family, a.summary,
                     ", ".join(f"`{o}`" for o in a.options) or "--",
                     ", ".join(f for f in forced if f) or "--"])
    return _md_table(["algorithm", "family", "what it is", "options", "forces"], rows)


def conventions_table() -> str:
    """One row per field of :class:`astar_study.Conventions`: the two presets and the
    values the field takes."""
    rows = []
    for f in dataclasses.fields(ast.Conventions):
        enum = conventions._ENUMS.get(f.name)
        options = [m.name.lower() for m in enum] if enum else ["4", "8"]
        rows.append([f"`{f.name}`", f"`{getattr(ast.THESIS, f.name)}`",
                     f"`{getattr(ast.MOVINGAI, f.name)}`",
                     ", ".join(f"`{o}`" for o in options)])
    return _md_table(["field", '`THESIS` (`"thesis"`)', '`MOVINGAI` (`"movingai"`)',
                      "values"], rows)


def _write_if_changed(path: Path, text: str) -> None:
    # Sphinx rebuilds the pages that include a file when its time changes.
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        path.parent.mkdir(exist_ok=True)
        path.write_text(text, encoding="utf-8")


def _drop_stale_stubs() -> None:
    """Remove the autosummary stubs of names no longer listed in api.md (autosummary
    writes stubs but never deletes one, and Sphinx warns of a page in no toctree)."""
    listed = set(re.findall(r"^ {3}(astar_study[\w.]*)\s*$", (HERE / "api.md").read_text(),
                            re.MULTILINE))
    for stub in (HERE / "generated").glob("*.rst"):
        if stub.stem not in listed:
            stub.unlink()


_drop_stale_stubs()
_write_if_changed(HERE / "_generated" / "algorithms.md", algorithms_table())
_write_if_changed(HERE / "_generated" / "conventions.md", conventions_table())
