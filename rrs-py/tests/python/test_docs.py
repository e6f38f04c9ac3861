"""The examples in the docstrings run and print what they say."""

import doctest

import pytest

import rrs


@pytest.mark.parametrize("obj", [rrs, rrs.Shaper, rrs.ReplayStats])
def test_docstring_examples(obj):
    finder = doctest.DocTestFinder(recurse=False)
    tests = finder.find(obj, obj.__name__, globs={})
    assert tests and tests[0].examples, f"{obj.__name__} has no example"
    runner = doctest.DocTestRunner()
    for t in tests:
        runner.run(t)
    assert runner.failures == 0


def test_wrapper_module_example():
    pytest.importorskip("gymnasium")
    import rrs.wrappers

    assert doctest.testmod(rrs.wrappers).failed == 0
