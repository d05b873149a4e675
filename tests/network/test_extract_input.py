"""``extract_network`` input rules: finite packs need an interior sub-box, overlaps, degenerate centres, types, repr."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.network import TessellationError, extract_network
from poregas.network.tessellation import _triangulate
from poregas.packing import Packing
from poregas.packing.packing import lens_volume


def test_the_suggested_sub_box_of_a_finite_pack_gives_a_clean_network(finney):
    # the whole Finney pack: pore porosity 0.35 vs 0.70 from the grains, 2.4 % negative pores, C_crit down to -0.97
    with pytest.raises(ValueError, match="needs sub_box inside it"):
        extract_network(finney)
    net = extract_network(finney, sub_box=finney.interior_box())
    assert net.n_negative_pores == 0
    assert net.throat_c_crit.min() > 1.0  # no throat wider than R_avg / 1.3 inside a dense pack
    assert net.porosity == pytest.approx(net.porosity_grains, abs=0.01)


def test_a_sub_box_reaching_past_the_hull_is_refused(finney):
    # (-11, 11)^3 has its corners 1.2 outside the hull: 0.05 % negative pores and C_crit down to -0.32
    with pytest.raises(ValueError, match=r"extract_network: sub_box \(-11, 11, -11, 11, -11, 11\) reaches outside the pack"):
        extract_network(finney, sub_box=(-11, 11, -11, 11, -11, 11))


def test_overlapping_grains_are_refused_by_index(mono_pack):
    c = mono_pack.centers.copy()
    c[7] = c[3] + [1e-9, 0, 0]  # the trial's case: centres 1e-9 apart
    pack = Packing(c, mono_pack.radii, mono_pack.box)
    with pytest.raises(ValueError, match=r"extract_network: grain 3 and grain 7 overlap by 200\.0% of the smaller radius"):
        extract_network(pack)
    c[7] = c[3]
    with pytest.raises(ValueError, match=r"grain 3 and grain 7 have the same centre"):
        extract_network(Packing(c, mono_pack.radii, mono_pack.box))
    with pytest.raises(ValueError, match="max_overlap must be >= 0"):
        extract_network(mono_pack, max_overlap=-1)


def test_grain_porosity_of_a_sub_box_counts_each_overlap_once():
    # simple cubic lattice, spacing 2, r = 1.02: every grain overlaps 6 neighbours (3.9 % of r); a sub-box holding
    # whole lattice cells has the lattice's solid fraction (V - 3 lens) / 8 (the old count gave V / 8)
    g = np.arange(7) * 2.0
    c = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    c = c + np.random.default_rng(0).uniform(-1e-7, 1e-7, c.shape)  # no co-spherical cells
    pack = Packing.finite(c, np.full(len(c), 1.02))
    net = extract_network(pack, sub_box=(3, 11, 3, 11, 3, 11))  # centres 4, 6, 8, 10 on each axis: 64 cells of 8
    solid = 4 / 3 * np.pi * 1.02**3 - 3 * lens_volume(1.02, 1.02, 2.0)
    assert net.porosity_grains == pytest.approx(1 - solid / 8.0, abs=1e-6)


def test_sub_box_partly_outside_the_periodic_cell_counts_the_images_grains(mono_pack):
    straddling = extract_network(mono_pack, sub_box=(-2, 3, 1, 6, 1, 6))
    inside = extract_network(mono_pack.translated([3.0, 0, 0]), sub_box=(1, 6, 1, 6, 1, 6))
    assert straddling.porosity_grains == pytest.approx(inside.porosity_grains, abs=1e-12)
    # the two estimates of a 5^3 sub-box (about 19 grain centres) differ by 0.000 +- 0.047 (mean +- sd,
    # 25 packs: the seed shifts 0-23 and 1000): 0.2 is 4 sd
    assert straddling.porosity_grains == pytest.approx(straddling.porosity, abs=0.2)


def test_coplanar_centres_give_one_line_naming_qhull_s_first_line():
    rng = np.random.default_rng(0)
    flat = np.column_stack([rng.uniform(0, 10, (40, 2)), np.zeros(40)])
    with pytest.raises(TessellationError) as info:
        _triangulate(flat, np.ones(40), regular=False)
    msg = str(info.value)
    assert msg.startswith("the grain centres are degenerate (all on a plane or a line, or too few); Qhull says: QH6154")
    assert "\n" not in msg
    pack = Packing.finite(flat, np.full(40, 0.3))
    with pytest.raises(ValueError, match=r"^extract_network: the 40 grain centres are degenerate .*Qhull says: QH\d+ [^\n]*$"):
        extract_network(pack, sub_box=(2, 8, 2, 8, -1, 1))


def test_non_packings_are_refused_with_a_type_error(tmp_path):
    with pytest.raises(TypeError, match=r"pack must be a Packing, got str \(read a file with poregas\.packing\.read_packing\)"):
        extract_network(str(tmp_path / "p.xyzr"))
    with pytest.raises(TypeError, match="pack must be a Packing, got ndarray"):
        extract_network(np.zeros((10, 4)))


def test_printing_a_network_gives_one_short_line(nets, finney_net):
    text = repr(nets[("mono", "delaunay")])
    assert text.startswith("PoreNetwork(periodic, delaunay, 400 grains, ") and "\n" not in text and len(text) < 200
    net = finney_net
    assert str(net) == (f"PoreNetwork(finite, delaunay, 4021 grains, {net.n_pores} pores, {net.n_throats} throats, "
                        f"{net.n_contacts} contacts, box 38.688 x 37.684 x 38.4, r_avg 1)")
