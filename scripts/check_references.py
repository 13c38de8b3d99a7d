#!/usr/bin/env python3
"""Check that every file reference in the repository's code and docs resolves.

Scans the tracked text files (Rust, Python, Markdown, TOML, shell) for
repository paths such as ``near_field/src/walls.rs`` or ``docs/physics.md``
and reports those that name no file or folder of the repository. A path is
looked up relative to the repository root, to the citing file's folder, to
the citing file's crate or package root (the nearest folder above it with a
``Cargo.toml`` or ``pyproject.toml``), and to a crate's ``src/``. Paths of
files that runs write (under ``runs/``, SPECFEM's ``OUTPUT_FILES/`` and
``DATA/``, and the like) are outputs, not references, and are skipped; so
are URLs.

It also refuses any mention of documents outside the repository: the docs
a clone carries are in ``docs/``.

Usage: ``python3 scripts/check_references.py [ROOT]``; exit status 1 with a
list of ``file:line: reference`` when something does not resolve.

>>> bool(PATH.search("see near_field/src/walls.rs for the walls"))
True
>>> is_output("runs/default/run.h5")
True
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

#: Extensions of files scanned.
SCANNED = {".rs", ".py", ".md", ".toml", ".sh"}

#: A repository path: at least one folder, a file name, and the extension
#: of a source, document or figure file (data files such as ``.h5`` and
#: ``.json`` are mostly outputs named in passing).
PATH = re.compile(
    r"(?<![\w./$:-])((?:\.\./|\./)?(?:[A-Za-z0-9_.-]+/)+[A-Za-z0-9_-][A-Za-z0-9_.-]*"
    r"\.(?:rs|py|md|toml|sh|png))(?![\w/])"
)

#: Documents that are not in the repository.
FOREIGN = re.compile(
    r"PHYSICS\.md|DESIGN\.md|NOTES-specfem|NOTES-dependencies|\.\./shared|(?<![\w/])shared/paper"
)

#: First components of paths that name outputs (written by runs, exports,
#: SPECFEM or the tests), not files of the repository.
OUTPUT_ROOTS = {
    "runs",
    "target",
    "OUTPUT_FILES",
    "DATA",
    "out",
    "output",
    "export",
    "exported",
    "tmp",
    "specfem_run",
    "run",
    "s2d",
    "s3d",
}


def is_output(ref: str) -> bool:
    """True when ``ref`` names something a run writes, or is a pattern
    with a placeholder folder (``DIR/run.h5``, ``OUT/fit.json``).

    >>> is_output("DIR/run.h5"), is_output("reference/runs/run1/run.h5")
    (True, True)
    >>> is_output("near_field/src/walls.rs")
    False
    """
    parts = ref.lstrip("./").split("/")
    first = parts[0]
    return (
        first in OUTPUT_ROOTS
        or first.startswith(("run_", "runs_", "<", "{"))
        or re.fullmatch(r"[A-Z_]+", first) is not None
        or "runs" in parts[:-1]
    )


def tracked_files(root: Path) -> list[Path]:
    """The repository's files (git's list where there is one)."""
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "ls-files"], capture_output=True, text=True, check=True
        ).stdout
        files = [root / line for line in out.splitlines() if line]
    except (OSError, subprocess.CalledProcessError):
        skip = {".git", "target", ".venv", "runs", "__pycache__"}
        files = []
        for d, dirs, names in os.walk(root):
            dirs[:] = [x for x in dirs if x not in skip and not x.endswith(".egg-info")]
            files += [Path(d) / n for n in names]
    return [f for f in files if f.suffix in SCANNED and f.is_file()]


def package_root(path: Path, root: Path) -> Path:
    """The nearest folder above ``path`` with a Cargo.toml or pyproject.toml."""
    for d in path.parents:
        if (d / "Cargo.toml").exists() or (d / "pyproject.toml").exists():
            return d
        if d == root:
            break
    return root


def resolves(ref: str, citing: Path, root: Path) -> bool:
    """Does ``ref`` name a file or folder, from any of the bases?"""
    pkg = package_root(citing, root)
    bases = [root, pkg, pkg / "src", root / "python", root / "specfem"]
    # The citing file's folder and those above it (an example's files cite
    # each other from their own folder).
    for d in [citing.parent, *citing.parents]:
        bases.append(d)
        if d == root:
            break
    return any((b / ref).exists() for b in bases)


def check(root: Path) -> list[str]:
    """``file:line: problem`` for every reference that does not resolve."""
    problems = []
    for f in tracked_files(root):
        if f.resolve() == Path(__file__).resolve():
            continue
        try:
            text = f.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        rel = f.relative_to(root)
        for no, line in enumerate(text.splitlines(), 1):
            if FOREIGN.search(line):
                problems.append(f"{rel}:{no}: names a document outside the repository")
            for m in PATH.finditer(line):
                ref = m.group(1)
                start = line[: m.start(1)]
                if "://" in line[max(0, m.start(1) - 80) : m.start(1)] or start.endswith("~/"):
                    continue
                if ref.startswith("/") or is_output(ref):
                    continue
                if not resolves(ref, f, root):
                    problems.append(f"{rel}:{no}: {ref} does not exist")
    return problems


def main() -> int:
    root = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parents[1])
    problems = check(root.resolve())
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} reference(s) do not resolve", file=sys.stderr)
        return 1
    print("every reference resolves")
    return 0


if __name__ == "__main__":
    sys.exit(main())
