"""make bench-instructions' reading of callgrind_annotate (hand-made lines of its format)."""
import pytest

from yade_scripts.bench import instructions

# Two runs of a case, 200 and 300 steps: what --inclusive=yes prints, cut to the rows it reads.
SHORT = """
--------------------------------------------------------------------------------
2,000,000 (100.0%)  PROGRAM TOTALS
--------------------------------------------------------------------------------
Ir                      file:function
--------------------------------------------------------------------------------
2,000,000 (100.0%)  ???:yade::Scene::moveToNextTimeStep() [/usr/lib/x86_64-linux-gnu/yade-double/libyade.so]
1,200,000 (60.00%)  ???:yade::PendularLoop::action() [/work/c/capillary_law/build/libPendularCapillary.so]
  300,000 (15.00%)  ???:int yade::pendular::lanes::four<yade::pendular::DryPairState>(yade::pendular::lanes::Contact<yade::pendular::DryPairState> const (&) [4], double) [/work/c/capillary_law/build/libPendularCapillary.so]
  500,000 (25.00%)  ???:yade::SphereNewtonIntegrator::action() [/work/c/capillary_law/build/libPendularCapillary.so]
   60,000 ( 3.00%)  ./math/../sysdeps/ieee754/dbl-64/s_sincos.c:__sincos_fma [/usr/lib/x86_64-linux-gnu/libm.so.6]
   40,000 ( 2.00%)  ./math/../sysdeps/ieee754/dbl-64/s_sin.c:__sincos_fma
  300,000 (15.00%)  ???:yade::InsertionSortCollider::action() [/usr/lib/x86_64-linux-gnu/yade-double/libpkg_common.so]
"""
LONG = """
3,000,000 (100.0%)  PROGRAM TOTALS
3,000,000 (100.0%)  ???:yade::Scene::moveToNextTimeStep() [/usr/lib/x86_64-linux-gnu/yade-double/libyade.so]
1,800,000 (60.00%)  ???:yade::PendularLoop::action() [/work/c/capillary_law/build/libPendularCapillary.so]
  450,000 (15.00%)  ???:int yade::pendular::lanes::four<yade::pendular::DryPairState>(yade::pendular::lanes::Contact<yade::pendular::DryPairState> const (&) [4], double) [/work/c/capillary_law/build/libPendularCapillary.so]
  800,000 (26.67%)  ???:yade::SphereNewtonIntegrator::action() [/work/c/capillary_law/build/libPendularCapillary.so]
  100,000 ( 3.33%)  ./math/../sysdeps/ieee754/dbl-64/s_sincos.c:__sincos_fma [/usr/lib/x86_64-linux-gnu/libm.so.6]
   50,000 ( 1.67%)  ./math/../sysdeps/ieee754/dbl-64/s_sin.c:__sincos_fma
  320,000 (10.67%)  ???:yade::InsertionSortCollider::action() [/usr/lib/x86_64-linux-gnu/yade-double/libpkg_common.so]
"""


def test_counts_drop_their_files_and_objects_and_sum_a_function_split_over_files():
    counts = instructions.inclusive_counts(SHORT)
    assert counts["PROGRAM TOTALS"] == 2_000_000
    assert counts["yade::PendularLoop::action()"] == 1_200_000
    assert counts["__sincos_fma"] == 100_000  # s_sincos.c's and s_sin.c's rows
    assert "Ir" not in counts and not any(k.startswith("???") for k in counts)


def test_a_step_is_the_difference_of_two_runs_over_the_steps_between():
    rows = instructions.per_step(instructions.inclusive_counts(SHORT), instructions.inclusive_counts(LONG), 100)
    assert rows["the step"] == pytest.approx(10_000)
    assert rows["PendularLoop"] == pytest.approx(6_000)
    assert rows["  its lanes"] == pytest.approx(1_500)  # a template's instances by its name up to <
    assert rows["SphereNewtonIntegrator"] == pytest.approx(3_000)
    assert rows["  sincos (orientation)"] == pytest.approx(500)
    assert rows["InsertionSortCollider"] == pytest.approx(200)
    assert rows["ForceResetter"] == 0 and rows["SimpleShearServo"] == 0  # not in these runs
