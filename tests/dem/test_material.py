"""Material: the contact-law parameters are checked by name; the stability limit of the time step."""

import numpy as np
import pytest

from poregas.dem import Material, critical_time_step, grain_inertia, grain_mass
from poregas.dem.material import grain_time_steps, scaled_masses


@pytest.mark.parametrize(("name", "value", "allowed"), [
    ("young", -1e8, r"young must be in \(0, inf\)"),
    ("young", 0.0, r"young must be in \(0, inf\)"),
    ("density", 0.0, r"density must be in \(0, inf\)"),
    ("density", -2650.0, r"density must be in \(0, inf\)"),
    ("friction", -0.1, r"friction must be in \[0, inf\)"),
    ("stiffness_ratio", -0.25, r"stiffness_ratio must be in \[0, 1000\]"),
    ("local_damping", 1.0, r"local_damping must be in \[0, 1\)"),
    ("viscous_damping", -0.5, r"viscous_damping must be in \[0, 1\)"),
    ("rolling_friction", -1.0, r"rolling_friction must be in \[0, inf\)"),
    ("bond_tensile", -5.0, r"bond_tensile must be in \[0, inf\)"),
    ("wall_friction", -0.2, r"wall_friction must be in \[0, inf\)"),
    ("young", float("nan"), r"young must be in"),
])
def test_non_physical_parameter_is_refused_naming_it(name, value, allowed):
    with pytest.raises(ValueError, match=allowed) as err:
        Material(**{name: value})
    assert "\n" not in str(err.value) and str(value) in str(err.value)


def test_non_number_parameter_is_a_type_error():
    with pytest.raises(TypeError, match="friction must be a number"):
        Material(friction="0.5")


def test_wall_friction_defaults_to_the_grain_friction_in_the_kernel_form():
    assert Material(friction=0.4).kernel_form()[-1] == 0.4
    assert Material(friction=0.4, wall_friction=0.0).kernel_form()[-1] == 0.0
    assert Material(friction=0.4, wall_friction=0.1).kernel_form()[2] == 0.4  # the grain friction kept


def test_masses_and_inertia_are_those_of_spheres_and_unit_thickness_disks():
    r = np.array([1e-3, 2e-3])
    m3 = grain_mass(r, 2000.0, 3)
    m2 = grain_mass(r, 2000.0, 2)
    np.testing.assert_allclose(m3, 2000.0 * 4 / 3 * np.pi * r**3, rtol=1e-15)
    np.testing.assert_allclose(m2, 2000.0 * np.pi * r**2, rtol=1e-15)
    np.testing.assert_allclose(grain_inertia(r, m3, 3), 0.4 * m3 * r**2, rtol=1e-15)
    np.testing.assert_allclose(grain_inertia(r, m2, 2), 0.5 * m2 * r**2, rtol=1e-15)


def test_critical_time_step_is_the_stiffest_spring_of_the_lightest_grain():
    # equal spheres: kn = E r, ks = 0.25 kn -> translation sqrt(m / (1.25 E r)); rotation
    # sqrt(0.4 m r^2 / (0.25 E r * r^2)) = sqrt(1.6 m / (E r)) is looser
    mat = Material(density=2650.0, young=1e8, stiffness_ratio=0.25)
    r = 1e-3
    m = 2650.0 * 4 / 3 * np.pi * r**3
    assert critical_time_step(np.full(3, r), mat, 3) == pytest.approx(np.sqrt(m / (1.25 * 1e8 * r)), rel=1e-14)
    # a small grain beside a large one: kn of the small one is 2 E r_s r_l / (r_s + r_l)
    rs, rl = 0.5e-3, 2e-3
    ms = 2650.0 * 4 / 3 * np.pi * rs**3
    kn = 2 * 1e8 * rs * rl / (rs + rl)
    assert critical_time_step(np.array([rs, rl]), mat, 3) == pytest.approx(np.sqrt(ms / (1.25 * kn)), rel=1e-14)
    # a large shear ratio makes rotation the limit: disk I = m r^2 / 2, kn = E t (t = 1 m), ks = 4 kn
    stiff = Material(stiffness_ratio=4.0)
    m2 = 2650.0 * np.pi * r**2
    rot = np.sqrt(0.5 * m2 * r**2 / (4.0 * 1e8 * r**2))
    trans = np.sqrt(m2 / (5.0 * 1e8))
    assert rot < trans
    assert critical_time_step(np.full(2, r), stiff, 2) == pytest.approx(rot, rel=1e-14)


def test_critical_time_step_of_disks_takes_the_stiffness_of_a_disk_of_modulus_e():
    # 2D: kn = 2 E t min(r1, r2) / (r1 + r2) is at most E t (equal partners, or a wall), for any size:
    # the lightest disk sets the step, sqrt(m_s / (1.25 E t))
    mat = Material(density=2650.0, young=1e8, stiffness_ratio=0.25)
    rs, rl = 0.5e-3, 2e-3
    ms = 2650.0 * np.pi * rs**2
    assert critical_time_step(np.array([rs, rl]), mat, 2) == pytest.approx(np.sqrt(ms / (1.25 * 1e8)), rel=1e-14)
    # the step scales as r (m ~ r^2, k independent of r), not as r^(1/2) as with kn = E r
    ratio = critical_time_step(np.full(2, 1e-2), mat, 2) / critical_time_step(np.full(2, 1e-3), mat, 2)
    assert ratio == pytest.approx(10.0, rel=1e-12)


def test_density_scaling_lifts_only_the_grains_below_the_floor_to_its_time_step():
    mat = Material(density=2650.0, young=1e8)
    r = np.array([0.05, 0.2, 0.5, 1.0, 2.0, 3.2]) * 1e-3  # a Table 1 S0 1.64 spread
    m, inertia = scaled_masses(r, mat, 3, floor_radius=0.5e-3)
    real_m = grain_mass(r, mat.density, 3)
    tau = grain_time_steps(r, mat, 3, m, inertia)
    floor = grain_time_steps(np.array([0.5e-3]), mat, 3, rmax=r.max())[0]
    keep = r >= 0.5e-3
    # grains at or above the floor keep their real mass and inertia bit for bit, ...
    assert np.array_equal(m[keep], real_m[keep])
    assert np.array_equal(inertia[keep], grain_inertia(r, real_m, 3)[keep])
    # ... the lighter ones are brought exactly to the floor's time step, which the smallest grain's real mass
    # would cut by sqrt((r / r_floor)^3 kn(r_floor) / kn(r)) (kn = 2 E r r_max / (r + r_max)): 10.7x here
    np.testing.assert_allclose(tau[~keep], floor, rtol=1e-13)
    kn = 2 * mat.young * r * r.max() / (r + r.max())
    assert critical_time_step(r, mat, 3) == pytest.approx(floor * np.sqrt(0.1**3 * kn[2] / kn[0]), rel=1e-12)
    assert float(tau.min()) == pytest.approx(floor, rel=1e-13)
    with pytest.raises(ValueError, match="floor_radius must be a finite number > 0"):
        scaled_masses(r, mat, 3, floor_radius=0.0)
