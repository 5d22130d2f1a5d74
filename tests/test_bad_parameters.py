"""Every bad parameter gives a clear Python error naming it, never a crash or a NaN."""
import math

import pytest
from yade import wrapper

from tests.pair import O, pair_scene, phys
from yade_scripts.pendular import capillary_physics, check_materials, functors
from yade_scripts.core.timestep import time_step

pytestmark = pytest.mark.yade

NAN = float("nan")


@pytest.mark.parametrize("kwargs,name", [
    (dict(volume=-1e-3), "volume"), (dict(volume=NAN), "volume"),
    (dict(volume_ratio=-1e-3), "volumeRatio"), (dict(volume_ratio=NAN), "volumeRatio"),
    (dict(surface_tension=-1), "surfaceTension"), (dict(surface_tension=NAN), "surfaceTension"),
    (dict(rupture_factor=-0.5), "ruptureFactor"), (dict(rupture_factor=NAN), "ruptureFactor"),
    (dict(damping_ratio=-1), "dampingRatio"), (dict(force_model="willett"), "forceModel"),
    (dict(volume=1e-3, volume_ratio=1e-3), "volumeRatio"),
])
def test_bad_liquid_parameter_raises_at_construction(kwargs, name):
    with pytest.raises(ValueError, match=name):
        capillary_physics(surface_tension=kwargs.pop("surface_tension", 1.0), **kwargs)


def test_bad_assignment_raises():
    ip2 = capillary_physics(surface_tension=1.0, volume_ratio=1e-3)
    with pytest.raises(ValueError, match="ruptureFactor"):
        ip2.ruptureFactor = -1.0


@pytest.mark.parametrize("attr,value", [("frictionAngle", NAN), ("frictionAngle", -0.1), ("young", -1.0),
                                        ("poisson", 0.7), ("density", 0.0)])
def test_bad_material_raises_when_scene_is_built(attr, value):
    mat = wrapper.FrictMat(young=1e5, poisson=0.3, frictionAngle=0.3, density=1.0)
    setattr(mat, attr, value)
    with pytest.raises(ValueError, match=attr):
        check_materials([mat])


def test_bad_material_at_first_step_is_inert_and_stops_the_run():
    # a scene built by hand, without the check: the C++ side must neither crash nor produce NaN
    pair_scene(capillary_physics(surface_tension=1.0, volume_ratio=1e-3), gap=-1e-3)
    O.materials[0].frictionAngle = NAN
    O.run(100, True)
    assert O.iter == 1  # stopped after the step that met it
    ip2 = functors(O.engines[2])[1]
    assert "frictionAngle" in ip2.materialError
    assert phys().fElastic == 0.0 and all(math.isfinite(x) for x in O.forces.f(1))


@pytest.mark.parametrize("kwargs,name", [(dict(pressure=-1.0), "pressure"), (dict(young=NAN), "young"),
                                         (dict(capillary_slope=-1.0), "capillary_slope")])
def test_bad_time_step_inputs(kwargs, name):
    args = dict(mass=1.0, young=1e6, poisson=0.3, a=1.0, pressure=1.0) | kwargs
    with pytest.raises(ValueError, match=name):
        time_step(**args)
