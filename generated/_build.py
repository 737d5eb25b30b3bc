"""Compile generated C into a cache of shared libraries, safely and on demand.

A library is keyed by the SHA-256 of everything that determines its bytes: the model's C
source, ``_support.c``, the compiler flags and the compiler's identity. Each library has a
sidecar holding the SHA-256 of its own file; a missing sidecar or a digest mismatch marks the
library corrupt and it is rebuilt. Builds hold a per-key file lock and publish with an
atomic ``os.replace``, so concurrent processes never see a half-written library.

The cache lives in ``$ILC_CACHE_DIR``, else ``$XDG_CACHE_HOME/ilc-walking``, else
``~/.cache/ilc-walking``. Set ``CC`` to choose the compiler.
"""

from __future__ import annotations

import contextlib
import fcntl
import functools
import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import List, Optional, Tuple

HERE = Path(__file__).resolve().parent
SUPPORT_C = HERE / "_support.c"
CFLAGS = ("-O2", "-fno-math-errno", "-fPIC", "-shared", "-std=c99")
COMPILE_TIMEOUT_S = 600


class BuildError(RuntimeError):
    """The C compiler was found but could not build a generated model."""


class CompilerMissing(RuntimeError):
    """No C compiler is available (the loader then falls back to CasADi's evaluator)."""


def cache_dir() -> Path:
    env = os.environ.get("ILC_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "ilc-walking"


def compiler_command() -> Optional[List[str]]:
    """The compiler command from ``$CC`` (default ``cc``), or ``None`` if it is not found."""
    words = shlex.split(os.environ.get("CC", "cc"))
    if not words:
        return None
    exe = shutil.which(words[0])
    return [exe, *words[1:]] if exe else None


@functools.lru_cache(maxsize=None)
def _compiler_identity(cc: Tuple[str, ...]) -> str:
    try:
        out = subprocess.run([*cc, "--version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError) as exc:
        raise CompilerMissing(f"C compiler {' '.join(cc)!r} does not run: {exc}") from exc
    return out.stdout.strip() or out.stderr.strip()


def build_key(c_source: Path, cc: List[str]) -> str:
    h = hashlib.sha256()
    for part in (c_source.read_bytes(), SUPPORT_C.read_bytes(), " ".join(CFLAGS).encode(),
                 " ".join(cc).encode(), _compiler_identity(tuple(cc)).encode()):
        h.update(part + b"\0")
    return h.hexdigest()


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _sidecar(lib: Path) -> Path:
    return lib.with_name(lib.name + ".sha256")


def is_valid(lib: Path) -> bool:
    """True if ``lib`` exists and matches the digest recorded when it was built."""
    try:
        return _sidecar(lib).read_text().strip() == _digest(lib)
    except OSError:
        return False


@contextlib.contextmanager
def _locked(path: Path):
    with open(path, "a+") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def library_path(model: str, c_source: Path) -> Tuple[Path, str]:
    """Where the library of ``model`` lives in the cache, and its build key."""
    cc = compiler_command()
    if cc is None:
        raise CompilerMissing(f"no C compiler found (CC={os.environ.get('CC', 'cc')!r})")
    key = build_key(c_source, cc)
    return cache_dir() / f"{model}-{key[:24]}.so", key


def ensure_library(model: str, c_source: Path, force: bool = False) -> Tuple[Path, str]:
    """Return a valid compiled library for ``model``, building it if missing or corrupt."""
    lib, key = library_path(model, c_source)
    if not force and is_valid(lib):
        return lib, key
    lib.parent.mkdir(parents=True, exist_ok=True)
    with _locked(lib.with_name(lib.name + ".lock")):
        if not force and is_valid(lib):  # another process built it while we waited
            return lib, key
        _compile(c_source, lib, key)
    return lib, key


def _compile(c_source: Path, lib: Path, key: str) -> None:
    cc = compiler_command()
    fd, tmp_name = tempfile.mkstemp(prefix=f".{lib.stem}-", suffix=".so.tmp", dir=lib.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    cmd = [*cc, *CFLAGS, f'-DILC_BUILD_KEY="{key}"', str(c_source), str(SUPPORT_C), "-o", str(tmp), "-lm"]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=COMPILE_TIMEOUT_S)
        if proc.returncode != 0:
            tail = "\n".join(proc.stderr.strip().splitlines()[-20:])
            raise BuildError(f"compiling {c_source.name} failed ({' '.join(cmd[:1])} exit {proc.returncode}):\n{tail}")
        side_tmp = tmp.with_name(tmp.name + ".sha256")
        side_tmp.write_text(_digest(tmp) + "\n")
        os.replace(tmp, lib)
        os.replace(side_tmp, _sidecar(lib))
    except subprocess.TimeoutExpired as exc:
        raise BuildError(f"compiling {c_source.name} timed out after {COMPILE_TIMEOUT_S} s") from exc
    finally:
        tmp.unlink(missing_ok=True)


def clean() -> int:
    """Remove every cached library; returns how many files were removed."""
    root, count = cache_dir(), 0
    if root.is_dir():
        for f in root.iterdir():
            if f.suffix in (".so", ".sha256", ".lock", ".tmp"):
                f.unlink(missing_ok=True)
                count += 1
    return count
