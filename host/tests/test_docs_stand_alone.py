"""The repository stands alone: no file names a path outside it, and every citation of a
reference page (``docs/reference/<page>.md §n``) points at a section that exists."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# Written in pieces so that this file does not match itself.
OUTSIDE_PATTERNS = ["../" + "shared", "/" + "work" + "/"]
CITATION = re.compile(r"docs/reference/([a-z0-9-]+)\.md[ )(]*§(\d+)")
HEADING = re.compile(r"^## §(\d+)\b", re.MULTILINE)


def _tracked_files() -> list[Path]:
    try:
        out = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: the tracked-file list is unavailable")
    files = [ROOT / name for name in out.decode().split("\0") if name]
    return [f for f in files if f.is_file() and f.suffix not in {".png", ".gif", ".mp4"}]


def _text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return ""


def test_no_file_names_a_path_outside_the_repository() -> None:
    hits = []
    for path in _tracked_files():
        for lineno, line in enumerate(_text(path).splitlines(), 1):
            if any(p in line for p in OUTSIDE_PATTERNS):
                hits.append(f"{path.relative_to(ROOT)}:{lineno}: {line.strip()}")
    assert not hits, "files name a path outside the repository:\n" + "\n".join(hits)


def test_reference_citations_point_at_existing_sections() -> None:
    sections: dict[str, set[str]] = {}
    for page in (ROOT / "docs" / "reference").glob("*.md"):
        sections[page.stem] = set(HEADING.findall(page.read_text(encoding="utf-8")))
    assert {"paper", "mlx90393", "due", "gait-numbers"} <= set(sections)
    cited = 0
    broken = []
    for path in _tracked_files():
        for page, number in CITATION.findall(_text(path)):
            cited += 1
            if number not in sections.get(page, set()):
                broken.append(f"{path.relative_to(ROOT)}: docs/reference/{page}.md §{number}")
    assert cited > 0, "no reference citations found: the pattern no longer matches the code"
    assert not broken, "citations of missing sections:\n" + "\n".join(broken)
