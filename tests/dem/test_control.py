"""Control: boundary driving is checked on construction (one line naming the entry) and against the box."""

import numpy as np
import pytest

from poregas.dem import Control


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
