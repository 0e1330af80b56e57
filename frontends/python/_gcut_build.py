"""A minimal in-tree PEP 517 build backend for the gcut package.

It needs nothing beyond the standard library, so `pip install ./frontends/python`
works on a fresh machine without downloading setuptools or wheel (and offline).
It packs gcut/ (with the libgcut.so copy that `make` put in gcut/_lib/) into a
wheel; the wheel is tagged for this platform when it holds a shared library.
"""
import base64
import hashlib
import os
import sysconfig
import tarfile
import zipfile

NAME = "gcut"
VERSION = "0.1.0"
HERE = os.path.dirname(os.path.abspath(__file__))
SUMMARY = ("Graph cuts for vision: ctypes binding of libgcut (max-flow, binary energies, "
           "multi-label optimizers)")


def _files():
    out = []
    for base, dirs, files in os.walk(os.path.join(HERE, NAME)):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for f in sorted(files):
            if f.endswith((".pyc", ".pyo")):
                continue
            full = os.path.join(base, f)
            out.append((full, os.path.relpath(full, HERE).replace(os.sep, "/")))
    return out


def _has_lib():
    return any("/_lib/" in rel for _, rel in _files())


def _tag():
    if not _has_lib():
        return "py3-none-any"
    plat = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    return "py3-none-" + plat


def _metadata():
    readme = ""
    p = os.path.join(HERE, "README.md")
    if os.path.exists(p):
        with open(p, encoding="utf-8") as f:
            readme = f.read()
    return ("Metadata-Version: 2.1\nName: %s\nVersion: %s\nSummary: %s\nLicense: BSD-2-Clause\n"
            "Requires-Python: >=3.8\nRequires-Dist: numpy>=1.17\n"
            "Description-Content-Type: text/markdown\n\n%s" % (NAME, VERSION, SUMMARY, readme))


def _wheel_info():
    return ("Wheel-Version: 1.0\nGenerator: gcut _gcut_build\nRoot-Is-Purelib: %s\nTag: %s\n"
            % ("false" if _has_lib() else "true", _tag()))


def _record_line(rel, data):
    h = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return "%s,sha256=%s,%d" % (rel, h, len(data))


def get_requires_for_build_wheel(config_settings=None):
    return []


def get_requires_for_build_sdist(config_settings=None):
    return []


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    di = "%s-%s.dist-info" % (NAME, VERSION)
    os.makedirs(os.path.join(metadata_directory, di), exist_ok=True)
    with open(os.path.join(metadata_directory, di, "METADATA"), "w", encoding="utf-8") as f:
        f.write(_metadata())
    with open(os.path.join(metadata_directory, di, "WHEEL"), "w") as f:
        f.write(_wheel_info())
    return di


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    di = "%s-%s.dist-info" % (NAME, VERSION)
    fname = "%s-%s-%s.whl" % (NAME, VERSION, _tag())
    records = []
    with zipfile.ZipFile(os.path.join(wheel_directory, fname), "w", zipfile.ZIP_DEFLATED) as z:
        for full, rel in _files():
            with open(full, "rb") as f:
                data = f.read()
            info = zipfile.ZipInfo(rel, date_time=(2020, 1, 1, 0, 0, 0))
            info.external_attr = (0o755 if rel.endswith(".so") else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
            records.append(_record_line(rel, data))
        for name, text in (("METADATA", _metadata()), ("WHEEL", _wheel_info())):
            data = text.encode("utf-8")
            z.writestr("%s/%s" % (di, name), data)
            records.append(_record_line("%s/%s" % (di, name), data))
        records.append("%s/RECORD,," % di)
        z.writestr("%s/RECORD" % di, "\n".join(records) + "\n")
    return fname


def build_sdist(sdist_directory, config_settings=None):
    base = "%s-%s" % (NAME, VERSION)
    fname = base + ".tar.gz"
    with tarfile.open(os.path.join(sdist_directory, fname), "w:gz") as t:
        for rel in ("pyproject.toml", "_gcut_build.py", "README.md"):
            if os.path.exists(os.path.join(HERE, rel)):
                t.add(os.path.join(HERE, rel), arcname=base + "/" + rel)
        for full, rel in _files():
            if "/_lib/" not in rel:
                t.add(full, arcname=base + "/" + rel)
        info = tarfile.TarInfo(base + "/PKG-INFO")
        data = _metadata().encode("utf-8")
        info.size = len(data)
        import io
        t.addfile(info, io.BytesIO(data))
    return fname
