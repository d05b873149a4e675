"""The network's index and image-shift arrays are int32 where they fit; every consumer gives the int64 answer."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from poregas.drainage import drain
from poregas.network import PoreNetwork, extract_network
from poregas.network.network import compact_index
from poregas.packing.known import finney_pack

INDEX_FIELDS = (
    "pore_grains",
    "throat_conns",
    "throat_shift",
    "throat_grains",
    "contact_grains",
    "contact_pore_ptr",
    "contact_pores",
    "contact_pore_shift",
    "pore_grain_shift",
    "pore_throats",
    "contact_shift",
)


def _widened(net: PoreNetwork) -> PoreNetwork:
    """The same network with every integer array as int64 (the layout of networks before int32 indices)."""
    kw = {f.name: getattr(net, f.name) for f in dataclasses.fields(net)}
    for k, v in kw.items():
        if isinstance(v, np.ndarray) and v.dtype.kind == "i":
            kw[k] = v.astype(np.int64)
    return PoreNetwork(**kw)


def test_compact_index_narrows_only_what_fits():
    assert compact_index(np.array([-3, 0, 2**31 - 1])).dtype == np.int32
    wide = np.array([0, 2**31])
    assert compact_index(wide).dtype == np.int64 and compact_index(wide) is wide
    floats = np.array([0.5])
    assert compact_index(floats) is floats


@pytest.mark.slow  # compiles the int64 variants of the drainage kernels (about 8 s)
def test_extracted_index_arrays_are_int32_and_drain_as_the_int64_network(mono_pack):
    fin = extract_network(finney_pack(), sub_box=(-5, 5, -5, 5, -5, 5))
    for net in (extract_network(mono_pack), fin):
        for name in INDEX_FIELDS + (("boundary_pores", "boundary_face") if not net.periodic else ()):
            assert getattr(net, name).dtype == np.int32, name
        wide = _widened(net)
        kw = {"sources": 3, "seed": 1} if net.periodic else {}
        a, b = drain(net, **kw), drain(wide, **kw)
        for name in ("drain_step", "connected_until", "invasion_curvature", "trapped"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
        for k in a.curve:
            np.testing.assert_array_equal(a.curve[k], b.curve[k], err_msg=k)
        assert a.threshold_curvature == b.threshold_curvature and a.sw_irreducible == b.sw_irreducible
