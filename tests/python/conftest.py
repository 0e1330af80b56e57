# pytest configuration for the Python binding's tests (make test-python).
# The package is imported from frontends/python unless an installed one is
# requested with GCUT_TEST_INSTALLED=1.
import os
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
PKG = os.path.join(ROOT, "frontends", "python")
if not os.environ.get("GCUT_TEST_INSTALLED") and PKG not in sys.path:
    sys.path.insert(0, PKG)
