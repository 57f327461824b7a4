#!/usr/bin/python3
"""scripts/check_layers.py passes on the repository and fails on a tree that
has an upward include, an include cycle, a source outside the areas, or a CLI
or Python binding file that includes a private header.

    /usr/bin/python3 tests/python/test_check_layers.py --source REPO --work DIR
"""
import sys

import tree_check_cases

BASE = {
    "plugin/include/jointkin/error.h": "",
    "plugin/src/support/error.cpp": '#include "jointkin/error.h"\n',
    "plugin/include/jointkin/model.h": '#include "jointkin/error.h"\n',
    "plugin/src/kinematics/model.cpp": '#include "jointkin/model.h"\n',
    "plugin/cli/main.cpp": '#include "jointkin/model.h"\n',
}
CASES = {
    "clean": ({}, None),
    "upward": ({"plugin/include/jointkin/error.h": '#include "jointkin/model.h"\n'},
               "support may use only nothing of ours"),
    "cycle": ({"plugin/include/jointkin/model.h": '#include "jointkin/other.h"\n',
               "plugin/include/jointkin/other.h": '#include "jointkin/model.h"\n',
               "plugin/src/kinematics/other.cpp": ""}, "include cycle"),
    "outside": ({"plugin/src/loose.cpp": ""}, "not in one of the areas"),
    "cli_private": ({"plugin/cli/main.cpp": '#include "support/bulk_math.h"\n',
                     "plugin/src/support/bulk_math.h": ""}, "not a public header"),
    "python_private": ({"plugin/python/core.cpp": '#include "support/bulk_math.h"\n',
                        "plugin/src/support/bulk_math.h": ""}, "not a public header"),
}

if __name__ == "__main__":
    sys.exit(tree_check_cases.main("check_layers.py", BASE, CASES))
