#!/usr/bin/python3
"""jointkin results (HDF5) to a tidy pandas DataFrame: the package's loader as
a command and as the module `jointkin_load` of older scripts.

The loader itself is jointkin.load (plugin/python/jointkin/results.py; its
docstring documents the table). This wrapper takes the installed package
when there is one, else that file of this source tree, which needs only h5py
and pandas (not the compiled module), so the script works from a plain clone:

    jointkin_load.py OUT.h5 [--subject S ...] [--trial T ...] [--joint J ...]
                     [--angle-set A ...] [--csv TIDY.csv] [--static]
"""
import importlib.util
import os
import sys

try:
    import jointkin.results as _loader
except ImportError:
    _path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "plugin",
                         "python", "jointkin", "results.py")
    _spec = importlib.util.spec_from_file_location("jointkin_load_impl", _path)
    _loader = importlib.util.module_from_spec(_spec)
    _spec.loader.exec_module(_loader)

globals().update({k: v for k, v in vars(_loader).items() if not k.startswith("__")})

if __name__ == "__main__":
    sys.exit(_loader.main())
