"""``make_distribution`` refuses arguments of the wrong type by name (not with a numpy ufunc error)."""

from __future__ import annotations

import pytest

from poregas.packing import make_distribution


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(kind="mono", mean_radius="1"), "mean_radius must be a number, got str"),
        (dict(kind="normal", std="0.3"), "std must be a number, got str"),
        (dict(kind="lognormal", sorting=[1.2]), "sorting must be a number, got list"),
        (dict(kind=3), "distribution kind must be a name"),
    ],
)
def test_a_wrong_type_is_refused_naming_the_parameter(kwargs, message):
    with pytest.raises(TypeError, match=message):
        make_distribution(**kwargs)
