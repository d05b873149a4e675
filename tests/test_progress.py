"""The one-off numba compilation notice, on a progress bar or as one line."""

import numba
from tqdm.auto import tqdm

from poregas.progress import COMPILING, compile_notice


def _fresh_kernels():
    # not cached: each compiles on its first call
    @numba.njit
    def f(x):
        return x + 1

    @numba.njit
    def g(x):
        return f(x) * 2  # compiles f inside g: nested events count once

    return f, g


def test_without_a_bar_the_first_compilation_prints_one_line(capsys):
    f, g = _fresh_kernels()
    with compile_notice():
        g(1)
        f(1.5)
    f(2j)  # compiled outside the block: silent
    assert capsys.readouterr().err.count(COMPILING) == 1


def test_a_bar_is_labelled_while_kernels_compile_and_restored_after(capsys):
    f, g = _fresh_kernels()
    seen = []
    bar = tqdm(total=2, desc="work")
    orig = bar.set_description_str

    def spy(desc=None, refresh=True):
        seen.append(desc)
        orig(desc, refresh)

    bar.set_description_str = spy
    with compile_notice(bar):
        g(1)
        bar.update(1)
        g(2)  # already compiled: no label
        bar.update(1)
    bar.close()
    assert seen == [f"work: {COMPILING}", "work"]


def test_a_cached_or_compiled_kernel_and_a_disabled_notice_say_nothing(capsys):
    f, g = _fresh_kernels()
    g(1)
    with compile_notice():
        g(3)  # compiled already
    with compile_notice(enabled=False):
        f(1.5)
    assert COMPILING not in capsys.readouterr().err
