"""Control: boundary driving is checked on construction (one line naming the entry) and against the box;
the servo's lag behind a moving load is the closed form of :mod:`poregas.dem.control`; a record's friction
override is the material with that friction."""

import hashlib

import numpy as np
import pytest

from poregas.dem import Control, DEMSimulation, Material
from poregas.dem.triaxial import wall_sample
from poregas.packing import Box, generate_packing


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"wall_stress": {"y+": 0.0}}, r"wall_stress\['y\+'\] must be > 0"),
    ({"wall_stress": {"x-": -1e5}}, r"wall_stress\['x-'\] must be > 0"),
    ({"cell_stress": {"z": -3.0}}, r"cell_stress\['z'\] must be > 0"),
    ({"wall_stress": {"w+": 1e5}}, r"unknown key 'w\+'"),
    ({"wall_velocity": {"y+": 1.0}, "wall_stress": {"y+": 1e5}}, "face y\\+ has both"),
    ({"strain_rate": {"x": 1.0}, "cell_stress": {"x": 1e5}}, "axis x has both"),
    ({"gain": 0.0}, r"gain must be in \(0, 1\]"),
    ({"n_steps": 0}, "n_steps must be an integer >= 1"),
    ({"max_wall_velocity": -1.0}, "max_wall_velocity must be a finite number > 0"),
    ({"strain_rate": {"x": float("inf")}}, r"strain_rate\['x'\] must be a finite number"),
    ({"memory": 1.0}, r"memory must be in \[0, 1\)"),
    ({"memory": -0.1}, r"memory must be in \[0, 1\)"),
    ({"friction": -0.5}, "friction must be a finite number >= 0"),
    ({"wall_friction": float("nan")}, "wall_friction must be a finite number >= 0"),
])
def test_bad_control_is_refused_in_one_line(kwargs, message):
    with pytest.raises(ValueError, match=message) as err:
        Control(**kwargs)
    assert "\n" not in str(err.value)


def test_faces_and_axes_must_suit_the_box():
    periodic = np.array([True, False])
    with pytest.raises(ValueError, match="face x\\+ on the periodic axis x"):
        Control(wall_stress={"x+": 1e5}).check_box(periodic)
    with pytest.raises(ValueError, match="wall axis y"):
        Control(cell_stress={"y": 1e5}).check_box(periodic)
    with pytest.raises(ValueError, match="face z- , which|face z-, which"):
        Control(wall_velocity={"z-": 1.0}).check_box(periodic)
    Control(wall_stress={"y+": 1e5}, strain_rate={"x": 1.0}).check_box(periodic)


def test_kernel_form_marks_each_face_and_axis():
    wmode, wtarget, wvel, cmode, ctarget, crate = Control(
        wall_velocity={"y-": 0.5}, wall_stress={"y+": 2e5}, cell_stress={"x": 3e5}).kernel_form(2)
    assert wmode.tolist() == [[0, 0], [1, 2]] and wtarget[1, 1] == 2e5 and wvel[1, 0] == 0.5
    assert cmode.tolist() == [2, 0] and ctarget[0] == 3e5 and crate.tolist() == [0.0, 0.0]


def _servo_lag(gain: float, memory: float, steps: int = 3000) -> tuple[float, float]:
    """(wall force - target, k v dt) once a sphere driven at v into a servo wall is steady (3D, one contact)."""
    r, L, v = 1e-3, 1e-2, 1e-3
    mat = Material(young=1e8)
    x = np.array([[L - r, L / 2, L / 2]])  # touching the x+ wall
    sim = DEMSimulation((x, np.array([r]), Box(np.full(3, L), False)), mat, driven=([0], [[v, 0.0, 0.0]]))
    target = 1e4  # Pa: 1 N on the 1 cm^2 wall, an overlap of 0.01 r
    row = sim.advance(steps, Control(wall_stress={"x+": target}, gain=gain, memory=memory,
                                     max_wall_velocity=1.0))
    kn = mat.young * r  # the wall rule of the contact law, also the servo's stiffness K
    return (row["wall_stress_x+"] - target) * L * L, kn * v * sim.dt


@pytest.mark.parametrize(("gain", "memory"), [(0.5, 0.0), (0.75, 0.8)])
def test_servo_wall_lags_a_moving_load_by_one_minus_memory_over_gain(gain, memory):
    # the wall retreats at v; in steady state d = gain e / k + memory d with d = -v dt, so the force exceeds the
    # target by (1 - memory) k v dt / gain: 2 k v dt for the plain rule, 0.267 k v dt for YADE's (7.5x less)
    lag, kvdt = _servo_lag(gain, memory)
    assert lag == pytest.approx((1.0 - memory) / gain * kvdt, rel=1e-6)


def _hash_after(material: Material, control: Control) -> str:
    pack = generate_packing(40, seed=2, mean_radius=1e-3)
    sim = DEMSimulation(wall_sample(pack), material, steps_per_record=300)
    for _ in range(3):
        sim.step(control)
    s = sim.state
    return hashlib.sha256(b"".join(np.ascontiguousarray(a).tobytes()
                                   for a in (s.x, s.v, s.w, s.pflt, s.wfs, s.wall_pos))).hexdigest()


def test_friction_of_a_record_is_the_material_with_that_friction_bit_for_bit():
    faces = ("x-", "x+", "y-", "y+", "z-", "z+")
    servo = {"wall_stress": {f: 1e5 for f in faces}}
    base = Material(friction=0.5, wall_friction=0.3, local_damping=0.2)
    switched = _hash_after(base, Control(**servo, friction=0.1, wall_friction=0.0))
    assert switched == _hash_after(Material(friction=0.1, wall_friction=0.0, local_damping=0.2), Control(**servo))
    assert switched != _hash_after(base, Control(**servo))
