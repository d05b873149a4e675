"""The ``aspect`` option of ``generate_packing``: rectangular periodic boxes, as dense and valid as a cube.

The checks are those of ``test_generate.py`` for the cube (packing fraction, largest overlap,
isostatic contacts), over three seeds. 1,000 equal spheres in a 1 x 1 x 4 box (shortest edge
11.8 R, about six grains across) pack to the cube's fraction: measured over seeds 0-9, 0.6439
+- 0.0009 (min 0.6428) against 0.6433 +- 0.0010 for the cube (20 seeds), so the cube's bound
0.639 holds with a 5 sd margin; 1,000 truncated-normal grains (std/mean 0.5), porosity 0.3285
+- 0.0015 (max 0.3300) against the cube's 0.3274 +- 0.0015 and the bound 0.34 (7 sd).
"""

from __future__ import annotations

import numpy as np
import pytest

from poregas.cli.main import build_parser
from poregas.cli.pack import config_from_args
from poregas.packing import PackConfig, pack_job
from poregas.packing.generate import generate_packing
from tests.packing.test_generate import _non_rattler_contacts

TALL = (1.0, 1.0, 4.0)


@pytest.fixture(scope="module")
def tall_packs(seed):
    return [generate_packing(1000, aspect=TALL, seed=seed(40 + k)) for k in range(3)]


def test_a_tall_box_has_the_asked_proportions_and_the_grains_volume_at_its_fraction(tall_packs):
    for pack in tall_packs:
        lx, ly, lz = pack.box.lengths
        assert (ly / lx, lz / lx) == (pytest.approx(1.0, rel=1e-15), pytest.approx(4.0, rel=1e-15))
        grains = float((4.0 / 3.0 * np.pi * pack.radii**3).sum())
        assert 1.0 - pack.porosity == pytest.approx(grains / (lx * ly * lz), rel=1e-12)
        assert np.all((pack.centers >= 0.0) & (pack.centers < pack.box.lengths))


def test_a_tall_pack_of_equal_spheres_is_as_dense_and_valid_as_a_cube_s(tall_packs):
    for pack in tall_packs:
        assert 1.0 - pack.porosity >= 0.639  # the cube's bound (see the module docstring)
        assert pack.max_overlap < 1e-3
        _, sep = pack.pairs_within(0.0)
        assert sep.size == 0 or sep.min() > -1e-9 * pack.mean_radius
        z, rattlers = _non_rattler_contacts(pack, 2e-3)  # isostatic, as in the cube's test
        assert z == pytest.approx(6.0, abs=0.2)
        assert rattlers < 0.06


def test_a_tall_pack_of_a_wide_normal_reaches_the_cube_s_porosity(seed):
    pack = generate_packing(1000, distribution="normal", std=0.5, aspect=TALL, seed=seed(44))
    assert pack.porosity <= 0.34 and pack.max_overlap < 1e-3


def test_a_tall_pack_at_a_porosity_target_has_exactly_that_porosity(seed):
    pack = generate_packing(600, aspect=(1.0, 2.0, 3.0), porosity=0.4, seed=seed(45))
    assert pack.porosity == pytest.approx(0.4, abs=1e-12) and pack.max_overlap == 0.0


def test_a_cube_s_aspect_gives_the_default_pack_bit_for_bit(seed):
    a = generate_packing(300, seed=seed(46))
    for aspect in ((1, 1, 1), (2.5, 2.5, 2.5)):
        b = generate_packing(300, seed=seed(46), aspect=aspect)
        assert np.array_equal(a.centers, b.centers) and np.array_equal(a.box.lengths, b.box.lengths)


def test_a_two_dimensional_rectangle(seed):
    pack = generate_packing(600, dim=2, aspect=(1, 3), seed=seed(47))
    assert pack.box.lengths[1] / pack.box.lengths[0] == pytest.approx(3.0, rel=1e-15)
    assert 1.0 - pack.porosity >= 0.83 and pack.max_overlap < 1e-3  # 2-D cube: 0.8434 +- 0.0010


@pytest.mark.parametrize(
    "aspect, error, message",
    [
        ("tall", TypeError, "aspect must be 3 numbers"),
        ((1, 4), ValueError, "aspect must be 3 finite numbers > 0"),
        ((1, 0, 4), ValueError, "aspect must be 3 finite numbers > 0"),
        ((1, float("inf"), 4), ValueError, "aspect must be 3 finite numbers > 0"),
        ((1, 1, 40), ValueError, "too few for a periodic box of aspect (1.0, 1.0, 40.0)"),
    ],
)
def test_a_bad_aspect_is_refused_naming_it(aspect, error, message):
    with pytest.raises(error) as e:
        generate_packing(200, aspect=aspect)
    assert message in str(e.value)


def test_pack_command_s_aspect_option_reaches_the_job_s_box(seed):
    args = build_parser().parse_args(["pack", "--n", "300", "--aspect", "1", "1", "4", "--seed", str(seed(48))])
    config = config_from_args(args)
    assert config.aspect == TALL
    box = pack_job(config).summary()["box"]
    assert box[2] / box[0] == pytest.approx(4.0, rel=1e-15)


def test_pack_config_refuses_an_aspect_of_the_wrong_length_naming_the_option():
    with pytest.raises(ValueError, match=r"--aspect: give 2 relative box lengths"):
        PackConfig(n=300, dim=2, aspect=(1, 1, 4))
