"""Compiling CasADi functions to C with the system compiler (CasADi's ``jit``).

Generated code lives in a private temporary directory that is removed when Python
exits, never in the user's working directory. Where no C compiler works, callers fall
back to CasADi's interpreted functions.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import os
import shutil
import tempfile

import casadi as ca

__all__ = ["compile_function", "jit_options", "jit_workspace"]


@functools.lru_cache(maxsize=1)
def jit_directory() -> str:
    """The private temporary directory for generated C code."""
    directory = tempfile.mkdtemp(prefix="tssopt-jit-")
    atexit.register(shutil.rmtree, directory, ignore_errors=True)
    return directory


def jit_options(flags: tuple[str, ...] = ("-O1",)) -> dict:
    """CasADi Function options that compile it in the private directory."""
    return {
        "jit": True,
        "compiler": "shell",
        "jit_name": "tssopt_jit",
        "jit_cleanup": False,
        "jit_options": {"flags": list(flags), "directory": jit_directory(), "cleanup": False},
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
