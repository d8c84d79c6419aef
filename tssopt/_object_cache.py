"""A C compiler wrapper that keeps compiled objects between runs.

CasADi's ``shell`` jit compiler runs ``COMPILER [flags] -c SOURCE -o OBJECT`` and then
links the object. :mod:`tssopt.compiled` points it at this script as

    python _object_cache.py CACHE_DIR COMPILER [flags] -c SOURCE -o OBJECT

so that an object whose source, flags and compiler are unchanged is copied from
``CACHE_DIR`` instead of being compiled again (CasADi's generated C for a function is
deterministic). Any other command is passed to the compiler unchanged. The script is run
by path, not as ``python -m tssopt...``, so it imports nothing but the standard library.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

MAX_OBJECTS = 256  # least recently used objects beyond this are removed
SOURCE_SUFFIXES = (".c", ".cpp", ".cc", ".cxx")


def _compiler_identity(compiler: str) -> bytes:
    """The compiler's own ``--version`` text (a compiler upgrade misses the cache)."""
    try:
        completed = subprocess.run([compiler, "--version"], capture_output=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return compiler.encode()
    return compiler.encode() + b"\0" + completed.stdout


def cache_key(compiler: str, arguments: list[str], source: Path, output: str) -> str:
    """SHA-256 of the compiler, the flags (not the file names) and the source text.

    CasADi prefixes a few helper symbols of some generated files with the file's random
    name; that name is replaced by a fixed one before hashing (the helpers' names do not
    matter to the loader, the functions' own names are in the source).
    """
    digest = hashlib.sha256(_compiler_identity(compiler))
    for argument in arguments:
        if argument not in (str(source), output):
            digest.update(argument.encode() + b"\0")
    digest.update(source.read_bytes().replace(source.stem.encode(), b"tssopt_source"))
    return digest.hexdigest()


def _store(obj: Path, cached: Path) -> None:
    """Copy ``obj`` into the cache atomically (concurrent runs may store the same key)."""
    cached.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=cached.parent, suffix=".part")
    os.close(handle)
    try:
        shutil.copyfile(obj, temporary)
        os.replace(temporary, cached)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)
    objects = sorted(cached.parent.glob("*.o"), key=lambda path: path.stat().st_mtime)
    for stale in objects[:-MAX_OBJECTS]:
        stale.unlink(missing_ok=True)


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print("usage: _object_cache.py CACHE_DIR COMPILER [ARGS...]", file=sys.stderr)
        return 2
    cache, compiler, arguments = Path(argv[0]), argv[1], argv[2:]
    sources = [a for a in arguments if a.endswith(SOURCE_SUFFIXES)]
    if "-c" not in arguments or "-o" not in arguments or len(sources) != 1:
        return subprocess.call([compiler, *arguments])
    output = arguments[arguments.index("-o") + 1]
    source = Path(sources[0])
    cached = cache / f"{cache_key(compiler, arguments, source, output)}.o"
    if cached.is_file():
        shutil.copyfile(cached, output)
        os.utime(cached)
        return 0
    code = subprocess.call([compiler, *arguments])
    if code == 0:
        try:
            _store(Path(output), cached)
        except OSError as error:  # a read-only or full cache only costs speed
            print(f"tssopt: could not keep the compiled object: {error}", file=sys.stderr)
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
