"""Runs the add-on's tests inside Blender:

    blender -b --factory-startup --python-exit-code 1 -P tests/blender/run.py [-- PYTEST ARGS]

Exits with pytest's code; "no tests collected" (5) counts as a failure.
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def main() -> int:
    sys.path.insert(0, os.path.join(ROOT, "addon"))
    sys.path.insert(0, HERE)
    try:
        import pytest
    except ImportError:
        print("tests/blender/run.py: pytest is not importable from Blender's Python "
              f"({sys.executable}); start Blender with pyenv's folders removed from PATH",
              file=sys.stderr)
        return 3
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    code = pytest.main(["-p", "no:cacheprovider", "-q", "--rootdir", HERE, HERE] + args)
    code = int(code)
    if code == 5:
        print("tests/blender/run.py: no tests were collected", file=sys.stderr)
        return 1
    return code


if __name__ == "__main__":
    sys.exit(main())
