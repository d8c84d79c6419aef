"""Compiling CasADi functions to C with the system compiler (CasADi's ``jit``).

Generated code lives in a private temporary directory that is removed when Python
exits, never in the user's working directory. Where no C compiler works, callers fall
back to CasADi's interpreted functions.

Compiled objects are kept between runs in :func:`cache_directory` (the compiler is
called through :mod:`tssopt._object_cache`), so a second run of the same model skips the
compilation: ``TSSOPT_CACHE_DIR`` moves the cache, ``TSSOPT_CACHE_DIR=off`` turns it off.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import os
import shlex
import shutil
import sys
import tempfile
from pathlib import Path

import casadi as ca

__all__ = ["cache_directory", "compile_function", "jit_options", "jit_workspace"]

CACHE_ENVIRONMENT = "TSSOPT_CACHE_DIR"
_WRAPPER = Path(__file__).with_name("_object_cache.py")


def cache_directory() -> Path | None:
    """Where compiled objects are kept between runs, or None if the cache is off.

    ``$TSSOPT_CACHE_DIR`` if set (``off``, ``0`` or empty: no cache), else
    ``$XDG_CACHE_HOME/tssopt/objects``, else ``~/.cache/tssopt/objects``.
    """
    setting = os.environ.get(CACHE_ENVIRONMENT)
    if setting is not None:
        if setting.strip().lower() in ("", "0", "off", "false", "no"):
            return None
        return Path(setting).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "tssopt" / "objects"


def _compiler_command() -> str | None:
    """The ``compiler`` of CasADi's shell jit: the system compiler through the cache."""
    cache = cache_directory()
    compiler = shutil.which("gcc") or shutil.which("cc")
    if cache is None or compiler is None:
        return None
    parts = (sys.executable, str(_WRAPPER), str(cache), compiler)
    return " ".join(shlex.quote(part) for part in parts)


@functools.lru_cache(maxsize=1)
def jit_directory() -> str:
    """The private temporary directory for generated C code."""
    directory = tempfile.mkdtemp(prefix="tssopt-jit-")
    atexit.register(shutil.rmtree, directory, ignore_errors=True)
    return directory


def jit_options(flags: tuple[str, ...] = ("-O1",)) -> dict:
    """CasADi Function options that compile it in the private directory (through the
    object cache, when it is on)."""
    compiler = {"flags": list(flags), "directory": jit_directory(), "cleanup": False}
    command = _compiler_command()
    if command is not None:
        compiler["compiler"] = command
    return {
        "jit": True,
        "compiler": "shell",
        "jit_name": "tssopt_jit",
        "jit_cleanup": False,
        "jit_options": compiler,
    }


@contextlib.contextmanager
def jit_workspace(enabled: bool = True):
    """Work in the private directory while CasADi writes generated code (some of it goes
    next to the working directory whatever the options say)."""
    if not enabled:
        yield
        return
    previous = os.getcwd()
    os.chdir(jit_directory())
    try:
        yield
    finally:
        os.chdir(previous)


def compile_function(function: ca.Function, flags: tuple[str, ...] = ("-O1",)) -> ca.Function:
    """``function`` compiled to C (raises RuntimeError if compiling fails)."""
    with jit_workspace():
        return ca.Function(
            function.name() + "_c",
            function.sx_in(),
            function.call(function.sx_in()),
            function.name_in(),
            function.name_out(),
            jit_options(flags),
        )
