#!/usr/bin/python3
"""scripts/check_standalone.py passes on the repository and fails on a tree
where a test, doc, script, source or build file refers to the workspace's
shared folder; files outside its scope are not its business.

    /usr/bin/python3 tests/python/test_check_standalone.py --source REPO --work DIR
"""
import sys

import tree_check_cases

# The forbidden texts are written in pieces so that this file does not contain them.
SHARED = "shared"
BASE = {
    "README.md": "# tool\nSee docs/method.md.\n",
    "tests/CMakeLists.txt": 'set(DATA "${PROJECT_SOURCE_DIR}/tests/data")\n',
    "examples/notes.txt": f"made from ../{SHARED}/data once\n",  # outside the scope
}
CASES = {
    "clean": ({}, None),
    "test_data": ({"tests/CMakeLists.txt": f'set(D "${{PROJECT_SOURCE_DIR}}/../{SHARED}/data")\n'},
                  f"tests/CMakeLists.txt:1: refers to '../{SHARED}'"),
    "readme": ({"README.md": f"# tool\n\nThe method: {SHARED}/seed/notes.txt\n"},
               f"README.md:3: refers to '{SHARED}/seed'"),
    "absolute": ({"scripts/run.sh": f"cat /work/{SHARED}/SPEC.md\n"},
                 f"scripts/run.sh:1: refers to '/work/{SHARED}'"),
    "docs": ({"docs/method.md": f"x\ny\nfrom {SHARED}/data/c3d\n"},
             f"docs/method.md:3: refers to '{SHARED}/data'"),
    "source": ({"plugin/src/a.cpp": f'const char* p = "../{SHARED}/x";\n'}, "plugin/src/a.cpp:1"),
    "ci": ({".ci/run": f"ls ../{SHARED}\n"}, ".ci/run:1"),
    "model": ({"models/m.xml": f"<!-- /work/{SHARED}/seed -->\n"}, "models/m.xml:1"),
}

if __name__ == "__main__":
    sys.exit(tree_check_cases.main("check_standalone.py", BASE, CASES))
