"""`pip install ./frontends/python` works and the installed package imports and
runs with the library shipped inside it (no compiler, no network: the build
backend is frontends/python/_gcut_build.py, standard library only; --no-index)."""
import os
import subprocess
import sys
import tempfile

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
PKG = os.path.join(ROOT, "frontends", "python")


def test_pip_install_target_and_import():
    if not os.path.exists(os.path.join(PKG, "gcut", "_lib", "libgcut.so")):
        pytest.skip("frontends/python/gcut/_lib/libgcut.so missing: run `make` first")
    with tempfile.TemporaryDirectory() as tmp:
        target = os.path.join(tmp, "site")
        build_tmp = os.path.join(tmp, "src")
        # copy the tree so the build does not write into the repository
        subprocess.run([sys.executable, "-c",
                        "import shutil,sys; shutil.copytree(sys.argv[1], sys.argv[2], "
                        "ignore=shutil.ignore_patterns('build', '*.egg-info', '__pycache__'))",
                        PKG, build_tmp], check=True)
        r = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-index",
                            "--no-deps", "--target", target, build_tmp],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr
        env = dict(os.environ)
        env.pop("GCUT_LIBRARY", None)
        env["PYTHONPATH"] = target
        code = ("import gcut, os; g = gcut.Graph(); g.add_nodes(2); g.add_tedge(0, 3, 0); "
                "g.add_tedge(1, 0, 3); g.add_edge(0, 1, 1.5, 0); print(g.maxflow()); "
                "print(os.path.realpath(gcut.library_path)); "
                "from gcut.compat import gco, maxflow; print('ok')")
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           cwd=tmp, env=env)
        assert r.returncode == 0, r.stderr
        flow, path, ok = r.stdout.split()
        assert float(flow) == 1.5
        assert path.startswith(os.path.realpath(target)), path   # the shipped copy
        assert ok == "ok"


def test_missing_library_gives_clear_import_error():
    with tempfile.TemporaryDirectory() as tmp:
        # the package alone, without _lib/ and outside the source tree
        subprocess.run([sys.executable, "-c",
                        "import shutil,sys; shutil.copytree(sys.argv[1], sys.argv[2], "
                        "ignore=shutil.ignore_patterns('_lib', '__pycache__'))",
                        os.path.join(PKG, "gcut"), os.path.join(tmp, "gcut")], check=True)
        env = dict(os.environ, GCUT_LIBRARY=os.path.join(tmp, "nope.so"), PYTHONPATH=tmp,
                   LD_LIBRARY_PATH="")
        r = subprocess.run([sys.executable, "-c", "import gcut"], capture_output=True,
                           text=True, cwd=tmp, env=env)
        if r.returncode == 0:
            pytest.skip("a system-wide libgcut is installed")
        assert "LibraryNotFound" in r.stderr and "GCUT_LIBRARY" in r.stderr
