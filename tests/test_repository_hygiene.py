"""The repository states one licence, and its text cites no tracker numbers.

The licence is the one in ``LICENSE``: ``pyproject.toml``'s ``license`` and every README
sentence that gives the package's own licence name the same one. No source, test or
document file refers to an issue by number (history belongs in CHANGELOG.md, in words).
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TEXT_SUFFIXES = {".py", ".md", ".toml", ".txt", ".cfg", ".ini", ".yml", ".yaml", ".xml", ".json"}
ISSUE_NUMBER = re.compile(r"\bissues?\s*(?:no\.?\s*)?#?\d", re.IGNORECASE)
PACKAGE_LICENCE = re.compile(r"the package itself is ([A-Za-z0-9.-]+)|([A-Za-z0-9.-]+) \(this package\)")


def _licence_of_license_file() -> str:
    first = (ROOT / "LICENSE").read_text().splitlines()[0].strip()
    assert first.endswith(" License"), f"LICENSE starts {first!r}, not '<name> License'"
    return first.removesuffix(" License")


def _text_files() -> list[Path]:
    roots = [ROOT / "src", ROOT / "tests", ROOT / "docs", ROOT / ".ci"]
    files = [p for r in roots if r.exists() for p in r.rglob("*")
             if p.is_file() and (p.suffix in TEXT_SUFFIXES or p.parent.name == ".ci") and "__pycache__" not in p.parts]
    return files + [p for p in (ROOT / "README.md", ROOT / "CHANGELOG.md", ROOT / "pyproject.toml") if p.exists()]


def test_pyproject_and_the_readme_give_the_licence_file_s_licence():
    licence = _licence_of_license_file()
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == licence  # an SPDX expression
    stated = {a or b for a, b in PACKAGE_LICENCE.findall((ROOT / "README.md").read_text())}
    assert stated == {licence}, f"the README gives the package's licence as {sorted(stated)}; LICENSE says {licence}"


def test_no_file_cites_an_issue_by_number():
    hits = [f"{p.relative_to(ROOT)}:{n}: {line.strip()}" for p in _text_files()
            for n, line in enumerate(p.read_text(errors="replace").splitlines(), 1) if ISSUE_NUMBER.search(line)]
    assert not hits, "issue numbers cited:\n" + "\n".join(hits)


def test_the_issue_number_check_flags_a_citation():
    word = "Issue"  # spelled apart, so this file does not cite one itself
    assert ISSUE_NUMBER.search(f"the case of {word} 9: f_zP = 651 N")
    assert ISSUE_NUMBER.search(f"see {word.lower()} #12")
    assert not ISSUE_NUMBER.search("the issue's ranges") and not ISSUE_NUMBER.search("colour #1f77b4")
