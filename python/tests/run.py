"""The pytest suite as ctest runs it: skipped (exit 77) with a message where numpy or pytest is missing."""

import pathlib
import sys

try:
    import numpy  # noqa: F401
    import pytest
except ImportError as missing:
    print(f"python_tests skipped: {missing} (install python3-numpy python3-pytest: scripts/install-deps)")
    sys.exit(77)

# No .pytest_cache in the source tree.
sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", str(pathlib.Path(__file__).parent)]))
