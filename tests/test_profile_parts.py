"""make profile's sorting of perf samples into the parts of a step (hand-made report lines)."""
import pytest

from yade_scripts.bench import profile as profile_step

REPORT = """
    30.00%  libPendularCapillary.so  [.] yade::PendularLoop::action() [clone ._omp_fn.0]
    20.00%  libpkg_dem.so            [.] yade::Ig2_Sphere_Sphere_ScGeom::go(...)
    10.00%  libPendularCapillary.so  [.] yade::pendular::Maugis<1>::force(double)
     5.00%  libpkg_dem.so            [.] 0x000000000000a010
     2.50%  libfoo.so                [.] mystery
     4.00%  libPendularCapillary.so  [.] void yade::PendularLoop::step<yade::pendular::WetPairState, yade::pendular::WetPairClass>(std::vector<yade::pendular::WetPairState>&, yade::pendular::PairClasses<yade::pendular::WetPairClass>&)
     3.00%  libPendularCapillary.so  [.] int yade::pendular::lanes::four<yade::pendular::WetPairState>(yade::pendular::lanes::Contact<yade::pendular::WetPairState> const (&) [4], double)
     1.00%  libPendularCapillary.so  [.] yade::pendular::currentGeometry(yade::pendular::BodySlot const&, yade::pendular::BodySlot const&)
# a comment line
"""


def test_samples_are_summed_into_parts_and_unnamed_code_goes_with_the_symbol_before_it():
    cache = {"libpkg_dem.so": [(0x9000, "yade::Ig2_Sphere_Sphere_ScGeom::go"), (0xa000, "yade::NewtonIntegrator::action()")]}
    libraries = {"libpkg_dem.so": "/nowhere/libpkg_dem.so"}
    assert profile_step.symbol_name("libpkg_dem.so", "0x000000000000a010", libraries, cache) == \
        "code after yade::NewtonIntegrator::action()"
    assert profile_step.symbol_name("libpkg_dem.so", "0x0000000000000010", libraries, cache) == "0x0000000000000010"
    shares = profile_step.parts(REPORT)  # no libraries: the unnamed address stays unplaced
    by_word = {name.split()[0]: share for name, share in shares.items() if share}
    # the pass (its template arguments name pendular:: types) is the loop's, not the law's
    assert by_word == pytest.approx({"loop:": 34.0, "lanes": 3.0, "geometry": 21.0, "law": 10.0, "other": 7.5})
