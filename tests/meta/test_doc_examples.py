"""Meta-test: every ```python block of README.md and docs/*.md runs.

The blocks of one page run in order in one namespace (a later block may use what an
earlier one made), in a fresh working folder, with matplotlib's non-interactive
backend. A block asserts what it shows where it can; one that raises fails its page.
Nothing is skipped: a page whose example cannot run here must change its example.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```python[ \t]*\n(?P<code>.*?)^```[ \t]*$", re.MULTILINE | re.DOTALL)


def python_blocks(page: Path) -> list[tuple[int, str]]:
    """``(line number, code)`` of every fenced python block of ``page``."""
    text = page.read_text(encoding="utf-8")
    return [(text.count("\n", 0, match.start()) + 2, match["code"])
            for match in FENCE.finditer(text)]


def test_the_pages_have_examples():
    counts = {page.name: len(python_blocks(page)) for page in PAGES}
    assert counts["README.md"] >= 1
    assert sum(counts.values()) >= 2, counts


def test_the_block_reader_finds_fenced_python_only():
    page = "text\n```python\nx = 1\n```\n```bash\nls\n```\n```python\ny = x + 1\n```\n"
    blocks = [(page.count("\n", 0, m.start()) + 2, m["code"]) for m in FENCE.finditer(page)]
    assert blocks == [(3, "x = 1\n"), (9, "y = x + 1\n")]


@pytest.mark.parametrize("page", [p for p in PAGES if python_blocks(p)],
                         ids=lambda page: str(page.relative_to(ROOT)))
def test_python_examples_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict[str, object] = {"__name__": f"example:{page.name}"}
    for line, code in python_blocks(page):
        where = f"{page.relative_to(ROOT)}:{line}"
        # compiled under the page's name and line, so a traceback points into the page
        exec(compile("\n" * (line - 1) + code, where, "exec"), namespace)  # noqa: S102
