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
import ctypes
import functools
import io
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import warnings
from collections import OrderedDict
from collections.abc import Callable, Hashable
from pathlib import Path

import casadi as ca

__all__ = [
    "BoundedCache",
    "build_integrator",
    "cache_directory",
    "captured_output",
    "compile_flags",
    "compile_function",
    "error_line",
    "jit_options",
    "jit_workspace",
    "objects_are_kept",
]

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


def _system_compiler() -> str | None:
    return shutil.which("gcc") or shutil.which("cc")


@functools.lru_cache(maxsize=1)
def _compiler_is_gcc() -> bool:
    compiler = _system_compiler()
    if compiler is None:
        return False
    if Path(compiler).name.startswith("gcc"):
        return True
    try:
        completed = subprocess.run([compiler, "--version"], capture_output=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return False
    return b"Free Software Foundation" in completed.stdout


def compile_flags() -> tuple[str, ...]:
    """The flags the collocation functions and the interval integrator are compiled with.

    -O1, and with gcc without its dominator optimisations: on the large straight-line
    functions CasADi generates they make gcc's register allocation most of the compile
    time. Measured on the three-satellite collocation Hessian of a profile design
    (`problems/variants/v04_retrieve3_short.yaml`, 68k instructions, 1.6 MB of C): 42.5 s
    at -O1 and 6.0 s without them (v10_deploy3: 38.9 and 5.8 s); the code runs 6 % slower
    (0.0340 against 0.0320 ms a point) and gives the same numbers to the last bit (IEEE
    arithmetic either way). Two satellites' (5.7-6.5 s) and six's (88 s) are not helped.
    """
    return ("-O1", "-fno-tree-dominator-opts") if _compiler_is_gcc() else ("-O1",)


def objects_are_kept() -> bool:
    """True when compiled objects are kept between runs (a compiler and the cache on)."""
    return _compiler_command() is not None


def _compiler_command() -> str | None:
    """The ``compiler`` of CasADi's shell jit: the system compiler through the cache."""
    cache = cache_directory()
    compiler = _system_compiler()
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


def jit_options(flags: tuple[str, ...] | None = None) -> dict:
    """CasADi Function options that compile it in the private directory (through the
    object cache, when it is on), with ``flags`` or :func:`compile_flags`."""
    flags = compile_flags() if flags is None else flags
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


def compile_function(function: ca.Function, flags: tuple[str, ...] | None = None) -> ca.Function:
    """``function`` compiled to C, with ``flags`` or :func:`compile_flags` (raises
    RuntimeError if compiling fails)."""
    with jit_workspace():
        return ca.Function(
            function.name() + "_c",
            function.sx_in(),
            function.call(function.sx_in()),
            function.name_in(),
            function.name_out(),
            jit_options(flags),
        )


def error_line(error: Exception) -> str:
    """The last line of a (CasADi) error message, the one that says what failed."""
    lines = str(error).strip().splitlines()
    return lines[-1] if lines else type(error).__name__


def build_integrator(
    name: str,
    plugin: str,
    dae: dict,
    t0: float,
    grid,
    options: dict,
    *,
    jit: dict | None,
    failure: str,
    stacklevel: int = 3,
):
    """``casadi.integrator``, compiled with the ``jit`` options when given.

    If compiling fails (no working C compiler), warn ``failure`` with ``{}`` replaced by
    why, and build the same integrator interpreted: the one fallback of every integrator
    in tssopt.
    """
    if jit:
        try:
            # CasADi writes some generated C next to the working directory: build there.
            with jit_workspace():
                return ca.integrator(name, plugin, dae, t0, grid, {**options, **jit})
        except RuntimeError as error:
            message = failure.format(error_line(error))
            warnings.warn(message, RuntimeWarning, stacklevel=stacklevel)
    return ca.integrator(name, plugin, dae, t0, grid, options)


class BoundedCache:
    """A dict of at most ``size`` entries that forgets the least recently used first.

    For the built CasADi objects kept per process (integrators, point functions, input
    functions): each holds compiled code or a large expression graph, so none may grow
    without bound in a long session (a sweep, a notebook).
    """

    def __init__(self, size: int):
        self.size = size
        self._entries: OrderedDict = OrderedDict()

    def get(self, key: Hashable, build: Callable[[], object]):
        """The entry of ``key``, built by ``build()`` and kept if it is new."""
        if key in self._entries:
            self._entries.move_to_end(key)
            return self._entries[key]
        value = build()
        self._entries[key] = value
        while len(self._entries) > self.size:
            self._entries.popitem(last=False)
        return value

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, key: Hashable) -> bool:
        return key in self._entries

    def clear(self) -> None:
        self._entries.clear()


def _flush_c_streams() -> None:
    """fflush(NULL): write out what C code (IPOPT, SUNDIALS) holds in stdio buffers."""
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None).fflush(None)


@contextlib.contextmanager
def captured_output(descriptor: int = 1, buffer: list | None = None):
    """Collect what C code and Python write to a descriptor (1: stdout, 2: stderr).

    CasADi's plugins write to the descriptor itself (IPOPT's option errors, SUNDIALS'
    messages), Python code to ``sys.stdout``/``sys.stderr``: both are caught and, with
    ``buffer``, appended to it as one string when the block ends.
    """
    stream = sys.stdout if descriptor == 1 else sys.stderr
    redirect = contextlib.redirect_stdout if descriptor == 1 else contextlib.redirect_stderr
    stream.flush()
    _flush_c_streams()
    saved = os.dup(descriptor)
    python_side = io.StringIO()
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), descriptor)
        try:
            with redirect(python_side):
                yield
        finally:
            _flush_c_streams()
            os.dup2(saved, descriptor)
            os.close(saved)
            sink.seek(0)
            if buffer is not None:
                buffer.append(sink.read().decode(errors="replace") + python_side.getvalue())
