"""Check every internal link of the built site: each ``href`` and ``src`` of every HTML page
that is not an external address must name a file of the site, and its ``#anchor`` an id in
that page.

Sphinx's own ``linkcheck`` builder checks external addresses and raw relative paths, but
not the links it resolves itself nor the anchors in them; MyST's warnings cover the
Markdown pages' links at build time, and this covers the rest (the notebooks' outputs, the
theme, the API pages) after it. Usage: ``python docs/check_links.py docs/_build/html``;
prints one line per broken link and exits 1 if there is any.
"""

from __future__ import annotations

import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

#: Attributes that hold a link, per tag.
LINK_ATTRS = {"a": "href", "link": "href", "img": "src", "script": "src", "iframe": "src",
              "source": "src"}


class _Page(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.ids: set[str] = set()
        self.links: list[tuple[int, str]] = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        for key in ("id", "name"):
            if attrs.get(key):
                self.ids.add(attrs[key])
        target = attrs.get(LINK_ATTRS.get(tag, ""))
        if target:
            self.links.append((self.getpos()[0], target))


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8", errors="replace"))
    return page


def broken_links(site: Path) -> list[str]:
    """One line per broken internal link of the site in ``site``: page, line, link, why."""
    site = site.resolve()
    # _static/ holds the theme's files as shipped, templates among them, not pages
    pages = {p: _parse(p) for p in sorted(site.rglob("*.html"))
             if not p.relative_to(site).parts[0] == "_static"}
    problems = []
    for path, page in pages.items():
        for line, link in page.links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc:  # http:, mailto:, data:, javascript:, //host
                continue
            target = (path.parent / unquote(parts.path)).resolve() if parts.path else path
            where = f"{path.relative_to(site)}:{line}: {link}"
            if not target.is_relative_to(site):
                problems.append(f"{where}: points outside the site")
            elif target.is_dir():
                if not (target / "index.html").is_file():
                    problems.append(f"{where}: a folder without index.html")
            elif not target.is_file():
                problems.append(f"{where}: no such file")
            elif parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    problems.append(f"{where}: no anchor #{parts.fragment} in "
                                    f"{target.relative_to(site)}")
    return problems


def main(argv: list[str]) -> int:
    if len(argv) != 1 or not Path(argv[0]).is_dir():
        print("usage: python docs/check_links.py BUILT_SITE_FOLDER (e.g. docs/_build/html; "
              "make docs builds it)", file=sys.stderr)
        return 2
    problems = broken_links(Path(argv[0]))
    for p in problems:
        print(p)
    print(f"check_links: {len(problems)} broken internal link(s) in {argv[0]}",
          file=sys.stderr if problems else sys.stdout)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
