"""Compiled CasADi functions and the object cache kept between runs."""

import casadi as ca
import numpy as np
import pytest

from tssopt import _object_cache, compiled
from tssopt.model import build_model


def _function():
    x = ca.SX.sym("x", 4)
    return ca.Function("cached_test", [x], [ca.sin(x) * ca.sumsqr(x) + x[0] * x[3]])


def test_a_second_compilation_takes_the_object_from_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(compiled.CACHE_ENVIRONMENT, str(tmp_path))
    function = _function()
    point = np.array([0.3, -1.2, 2.0, 0.7])
    first = compiled.compile_function(function)
    objects = list(tmp_path.glob("*.o"))
    assert len(objects) == 1
    inode = objects[0].stat().st_ino
    second = compiled.compile_function(function)
    # A hit copies the stored object (same file); a miss would have replaced it.
    assert [p.stat().st_ino for p in tmp_path.glob("*.o")] == [inode]
    expected = np.asarray(function(point)).ravel()
    for compiled_function in (first, second):
        np.testing.assert_allclose(np.asarray(compiled_function(point)).ravel(), expected)


def test_the_cache_can_be_turned_off(tmp_path, monkeypatch):
    monkeypatch.setenv(compiled.CACHE_ENVIRONMENT, "off")
    assert compiled.cache_directory() is None
    assert "compiler" not in compiled.jit_options()["jit_options"]
    monkeypatch.setenv(compiled.CACHE_ENVIRONMENT, str(tmp_path))
    assert compiled.cache_directory() == tmp_path


@pytest.mark.parametrize("change", ["source", "flags"])
def test_the_key_ignores_the_random_file_name_but_not_the_code(tmp_path, change):
    one, two = tmp_path / "tssopt_jitAAAAAA.c", tmp_path / "tssopt_jitBBBBBB.c"
    body = "#define CASADI_PREFIX(ID) {stem}_ ## ID\nint f(void) {{ return {value}; }}\n"
    one.write_text(body.format(stem=one.stem, value=1))
    two.write_text(body.format(stem=two.stem, value=1))
    flags = ["-O1", "-fPIC", "-c"]
    key_one = _object_cache.cache_key("gcc", [*flags, str(one), "-o", "a.o"], one, "a.o")
    key_two = _object_cache.cache_key("gcc", [*flags, str(two), "-o", "b.o"], two, "b.o")
    assert key_one == key_two
    if change == "source":
        two.write_text(body.format(stem=two.stem, value=2))
    else:
        flags = ["-O2", "-fPIC", "-c"]
    key_changed = _object_cache.cache_key("gcc", [*flags, str(two), "-o", "b.o"], two, "b.o")
    assert key_changed != key_one


def test_the_compile_flags_change_no_number(tmp_path, monkeypatch):
    """gcc without its dominator optimisations (compile_flags) computes what -O1 does, to
    the last bit: the flags only change how long gcc takes (compiled.compile_flags)."""
    monkeypatch.setenv(compiled.CACHE_ENVIRONMENT, str(tmp_path))
    residual = build_model(2).residual  # M q'' - F of two satellites (1658 instructions)
    rng = np.random.default_rng(1)
    point = [rng.standard_normal(residual.size_in(i)) for i in range(residual.n_in())]
    plain = np.asarray(compiled.compile_function(residual, ("-O1",))(*point)).ravel()
    chosen = np.asarray(compiled.compile_function(residual)(*point)).ravel()
    assert np.array_equal(chosen, plain)
    assert np.all(np.isfinite(plain)) and np.max(np.abs(plain)) > 1
    if compiled._compiler_is_gcc():
        assert compiled.compile_flags() == ("-O1", "-fno-tree-dominator-opts")
    else:
        assert compiled.compile_flags() == ("-O1",)
