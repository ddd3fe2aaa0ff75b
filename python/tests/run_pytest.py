"""ctest's entry to one pytest file: exit 77 (ctest: skipped) when pytest is not installed;
pytest's exit code 5 (no tests collected) fails, since every file here holds tests."""

import sys

try:
    import pytest
except ImportError:
    print("pytest is not installed (Debian: python3-pytest): skipped")
    sys.exit(77)

code = pytest.main(["-q", "-p", "no:cacheprovider", *sys.argv[1:]])
if code == pytest.ExitCode.NO_TESTS_COLLECTED:
    print("run_pytest: no tests collected from", *sys.argv[1:])
    sys.exit(1)
sys.exit(int(code))
