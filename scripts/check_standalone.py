#!/usr/bin/python3
"""Checks that the repository stands alone: no test, doc, script, source or
build file refers to a folder beside the repository (the workspace's shared
folder, its sample data or its seed document). Tests read their sample files
from tests/data/; the method is summarised in docs/method.md.

Looks at the tracked files (git ls-files; every file when REPO is not a git
checkout) under tests/, docs/, scripts/, plugin/, config/, models/, .ci/ and
README.md, CMakeLists.txt. Exit 1, listing each file:line and what it names.

    /usr/bin/python3 scripts/check_standalone.py [REPO]
"""
import pathlib
import subprocess
import sys

SCOPE_DIRS = ("tests/", "docs/", "scripts/", "plugin/", "config/", "models/", ".ci/")
SCOPE_FILES = ("README.md", "CMakeLists.txt")
# Written in pieces so that this file does not name them itself.
_SHARED = "shared"
FORBIDDEN = ("../" + _SHARED, "/work/" + _SHARED, _SHARED + "/data", _SHARED + "/seed")


def candidate_files(repo):
    if (repo / ".git").exists():
        out = subprocess.run(["git", "-C", str(repo), "ls-files", "-z"], check=True,
                             capture_output=True).stdout
        names = [n for n in out.decode().split("\0") if n]
    else:
        names = [p.relative_to(repo).as_posix() for p in repo.rglob("*") if p.is_file()]
    return sorted(n for n in names if n in SCOPE_FILES or n.startswith(SCOPE_DIRS))


def find_references(repo):
    """(relative path, line number, forbidden text) of every reference."""
    found = []
    for name in candidate_files(repo):
        path = repo / name
        if not path.is_file():  # deleted in the work tree but still tracked
            continue
        data = path.read_bytes()
        for pattern in FORBIDDEN:
            needle = pattern.encode()
            at = data.find(needle)
            while at != -1:
                found.append((name, data.count(b"\n", 0, at) + 1, pattern))
                at = data.find(needle, at + 1)
    return sorted(set(found))


def main():
    repo = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)
    files = candidate_files(repo)
    found = find_references(repo)
    for name, line, pattern in found:
        print(f"{name}:{line}: refers to '{pattern}', outside the repository "
              "(ship the file under tests/data/ or docs/ instead)")
    print(f"check_standalone: {len(files)} files, {len(found)} references outside the repository")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
