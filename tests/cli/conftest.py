"""Shared fixtures for the tests of the `gcut` command-line tool.

The binary is build/bin/gcut (or $GCUT); tests run it as a subprocess and check
its output, its files and its exit status against independent computations.
"""
import os
import subprocess

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
GCUT = os.environ.get("GCUT", os.path.join(REPO, "build", "bin", "gcut"))
# The shared evaluation data, read-only; tests needing it skip when it is absent.
DATA = os.environ.get("GCUT_DATA", os.path.join(REPO, "..", "shared", "data"))


class Result:
    def __init__(self, p):
        self.rc = p.returncode
        self.out = p.stdout
        self.err = p.stderr

    @property
    def last(self):
        """The last printed line as a dict of key=value fields."""
        lines = [l for l in self.out.splitlines() if l.strip()]
        assert lines, "no output; stderr: " + self.err
        return dict(f.split("=", 1) for f in lines[-1].split())


def run(*args, check=None, timeout=120, cwd=None):
    p = subprocess.run([GCUT] + [str(a) for a in args], capture_output=True, text=True,
                       timeout=timeout, cwd=cwd or REPO)
    r = Result(p)
    if check is True:
        assert r.rc == 0, "gcut %s failed (%d): %s" % (" ".join(map(str, args)), r.rc, r.err)
    return r


@pytest.fixture
def gcut():
    assert os.path.exists(GCUT), "build gcut first (make)"
    return run


def values(path, *opts):
    """Samples of a file as gcut reads them (floats, x fastest, channels interleaved)."""
    r = run("info", path, "--values", *opts, check=True)
    lines = r.out.splitlines()
    import numpy as np
    info = dict(f.split("=", 1) for f in lines[-1].split())
    vals = np.array(" ".join(lines[:-1]).split(), dtype=np.float64)
    return vals, info
