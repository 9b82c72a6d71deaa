"""Every reference into the project's own documentation resolves, and nothing points outside it.

A design reference has one form: in parentheses, the file, a comma and the heading in double
quotes, e.g. ``(docs/design.md, "Frames")`` (single quotes are read too); it names a ``##`` or
``###`` heading of that file exactly. A Markdown link to a file with ``#`` and an anchor names
a heading by its GitHub anchor. File paths cited in README.md, docs/*.md and the
docstrings and comments of src/ and tests/ (``controller/estimation/estimation.py``, ``docs/benchmarks.md``,
a bare ``equality_qp.py``) must exist. Text only: no simulation runs here.
"""

from __future__ import annotations

import ast
import io
import re
import tokenize
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "compliant_walk"
TEXT_SUFFIXES = {".py", ".md", ".toml", ".xml", ".txt", ".cfg", ".json"}
CITED_SUFFIXES = (".py", ".md", ".toml", ".xml", ".json", ".png", ".txt", ".npz")
# built from pieces, so that this file does not contain them itself
FORBIDDEN = ("DESIGN" + ".md", ".." + "/shared", "/work" + "/shared")

# the heading reference: optional backslashes for a reference inside a Python string
HEADING_REFERENCE = re.compile(r"(docs/[\w.-]+\.md),\s*\\?([\"'])(.+?)\\?\2")
ANCHOR_REFERENCE = re.compile(r"(docs/[\w.-]+\.md)#([\w-]+)")
PATH_TOKEN = re.compile(r"(?<![\w./~<>-])((?:[\w.-]+/)+[\w.-]*)")
BARE_MODULE = re.compile(r"(?<![\w./-])([A-Za-z_]\w*\.py)\b")
MARKDOWN_LINK = re.compile(r"\]\(([^)\s]+)\)")


def scanned_files() -> list[Path]:
    """The text files of src/ and tests/, README.md and docs/*.md."""
    files = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    for folder in (ROOT / "src", ROOT / "tests"):
        files += sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix in TEXT_SUFFIXES
                        and "__pycache__" not in p.parts)
    return files


@cache
def headings(doc: Path) -> frozenset[str]:
    """The ``##`` and ``###`` headings of a Markdown file, as written."""
    found = set()
    for line in doc.read_text().splitlines():
        match = re.match(r"#{2,3} (.+?)\s*$", line)
        if match:
            found.add(match.group(1))
    return frozenset(found)


def anchor(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.lower()).replace(" ", "-")


@cache
def path_roots() -> frozenset[str]:
    """First components that make a cited path a claim about this repository."""
    packages = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    top = {p.name for p in ROOT.iterdir() if p.is_dir() and not p.name.startswith((".git", ".pytest"))}
    return frozenset(packages | (top - {".venv", "runs", "build", "dist"}) | {"compliant_walk", ".ci"})


@cache
def repo_file_names() -> frozenset[str]:
    return frozenset(p.name for folder in (ROOT / "src", ROOT / "tests") for p in folder.rglob("*.py"))


def prose(path: Path, text: str) -> str:
    """What a reader reads as documentation: a Markdown file whole; docstrings and comments of Python."""
    if path.suffix == ".md":
        return text
    if path.suffix != ".py":
        return ""
    parts = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            doc = ast.get_docstring(node, clean=False)
            if doc:
                parts.append(doc)
    for token in tokenize.generate_tokens(io.StringIO(text).readline):
        if token.type == tokenize.COMMENT:
            parts.append(token.string)
    return "\n".join(parts)


def _exists(cited: str, near: Path) -> bool:
    bases = (ROOT, ROOT / "src", PACKAGE, ROOT / near.parent)
    return any((base / cited).exists() for base in bases)


def broken_references(text: str, where: Path, prose_text: str | None = None) -> list[str]:
    """Every reference in ``text`` (a file at ``where``) that does not resolve, as messages.

    ``prose_text``: the part read for file paths (default: the whole text).
    """
    bad = []
    for doc_name, _, heading in HEADING_REFERENCE.findall(text):
        doc = ROOT / doc_name
        if not doc.is_file():
            bad.append(f"{where}: {doc_name} does not exist")
        elif heading not in headings(doc):
            bad.append(f"{where}: {doc_name} has no heading {heading!r}")
    for doc_name, slug in ANCHOR_REFERENCE.findall(text):
        doc = ROOT / doc_name
        if not doc.is_file() or slug not in {anchor(h) for h in headings(doc)}:
            bad.append(f"{where}: {doc_name}#{slug} does not resolve")
    body = text if prose_text is None else prose_text
    for cited in PATH_TOKEN.findall(body):
        cited = cited.rstrip(".")
        first = cited.split("/")[0]
        checked = cited.endswith("/") or cited.endswith(CITED_SUFFIXES)
        if first in path_roots() and checked and "{" not in cited and not _exists(cited, where):
            bad.append(f"{where}: cites {cited}, which does not exist")
    for name in BARE_MODULE.findall(body):
        if name not in repo_file_names():
            bad.append(f"{where}: cites {name}, which is no file of src/ or tests/")
    if where.suffix == ".md":
        for target in MARKDOWN_LINK.findall(text):
            if ":" in target:
                continue  # a URL
            file_part, _, slug = target.partition("#")
            doc = (ROOT / where.parent / file_part) if file_part else ROOT / where
            if not doc.exists():
                bad.append(f"{where}: links to {target}, which does not exist")
            elif slug and doc.suffix == ".md" and slug not in {anchor(h) for h in headings(doc)}:
                bad.append(f"{where}: links to {target}, a heading that does not exist")
    return bad


def test_every_reference_resolves():
    bad = []
    for path in scanned_files():
        text = path.read_text()
        bad += broken_references(text, path.relative_to(ROOT), prose(path, text))
    assert not bad, "\n".join(bad)


def outside_references(text: str, where: Path) -> list[str]:
    """Lines of ``text`` that point at notes outside the repository."""
    return [f"{where}:{n}: {line.strip()}" for n, line in enumerate(text.splitlines(), 1)
            if any(word in line for word in FORBIDDEN)]


def test_nothing_points_outside_the_repository():
    hits = [hit for path in scanned_files() for hit in outside_references(path.read_text(), path.relative_to(ROOT))]
    assert not hits, "\n".join(hits)


def test_design_headings_are_unique_and_the_reference_form_is_stated():
    lines = [line for line in (ROOT / "docs" / "design.md").read_text().splitlines() if re.match(r"#{2,3} ", line)]
    assert len(lines) == len(set(lines)), "two headings of docs/design.md read the same"
    assert "Robustness off the nominal point" in headings(ROOT / "docs" / "design.md")


def test_the_checker_flags_a_made_up_heading_a_missing_file_and_an_outside_reference():
    """The checks can fail: each kind of broken reference is reported, and good ones are not."""
    doc = "docs/" + "design.md"
    where = Path("src/compliant_walk/controller/probe.py")
    good = f'(see {doc}, "Touchdown observer") and {doc}#touchdown-observer, `controller/estimation/estimation.py`'
    assert broken_references(good, where) == []
    cases = {
        f'({doc}, "A heading nobody wrote")': "no heading",
        f"({doc}, 'Touchdown observers')": "no heading",
        '(docs/' + 'missing.md, "Frames")': "does not exist",
        f"{doc}#no-such-anchor": "does not resolve",
        "see `controller/no_such_module.py`": "does not exist",
        "the closed form (no_such_module.py)": "no file",
    }
    for text, message in cases.items():
        found = broken_references(text, where)
        assert found and message in found[0], (text, found)
    md = ROOT / "docs" / "probe.md"
    assert broken_references("![a figure](figures/none.png)", md.relative_to(ROOT))
    for word in FORBIDDEN:
        assert outside_references(f"good\nas the notes in {word} say\n", where) == [f"{where}:2: as the notes in {word} say"]
    # a folder merely named like the forbidden ones is no reference outside (spelled in pieces, as above)
    assert outside_references(doc + ", shared" + "/ and DESIGN notes", where) == []
