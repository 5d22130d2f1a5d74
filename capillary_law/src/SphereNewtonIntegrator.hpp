// A lean NewtonIntegrator for the periodic cell's free spheres, without per-thread maxima.
#pragma once

#include <pkg/dem/NewtonIntegrator.hpp>

namespace yade {

class PendularLoop;

class SphereNewtonIntegrator : public NewtonIntegrator {
	bool leanSettings() const;
	bool leanBodies();
	// The bodies' check holds until the body count changes or PendularSync meets a sync point
	// (after which Python may have changed a body).
	long checkedEpoch = -1;
	long checkedCount = -1;

public:
	void action() override;
	// Whether this step it integrates with PendularLoop's pair sums itself (lean settings, and
	// bodies already checked since the last sync point): the loop then leaves the ForceContainer be.
	bool takesLoopSums() const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(SphereNewtonIntegrator, NewtonIntegrator,
		R"""(:yref:`NewtonIntegrator` for a periodic cell of free spheres, in one parallel pass with OpenMP reductions: the same arithmetic, per body, as NewtonIntegrator's leap-frog with the mean-flow terms of ``Cell.homoDeform`` (the change of the velocity gradient since the previous step, its spin, the convective term) and the cell's velocity-gradient history (``prevVelGrad``, ``Cell.prevVelGrad``), so that the numbers are NewtonIntegrator's bit for bit. It gives the collider the same ``maxVelocitySq`` (the bounds' displacement flags), without NewtonIntegrator's per-thread maxima (adjacent doubles every thread writes for every body, which two threads keep pulling from each other's cache). It also checks that every body's state is finite, for :yref:`FiniteStateGuard` (which then skips its own pass).

With a :yref:`PendularLoop` (and its :yref:`PendularSync`) it also writes the moved bodies into the loop's gathered arrays, which the loop then reads at the next step instead of gathering them. What it does not do falls back to NewtonIntegrator itself for the step: Cundall damping (``damping`` > 0), energy tracking, density scaling, a ``mask``, an aperiodic scene, or any body that is a clump or clump member, is aspherical or has blocked degrees of freedom.)""",
		((long,leanSteps,0,(Attr::readonly|Attr::noSave),"Steps integrated on the lean path (the others fell back to NewtonIntegrator)."))
		((long,finiteCheckedIter,-1,(Attr::readonly|Attr::noSave|Attr::hidden),"Step whose bodies were checked for finite state."))
		((long,firstNonFinite,-1,(Attr::readonly|Attr::noSave|Attr::hidden),"Id of the first body whose state was not finite in that step (-1: none)."))
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(SphereNewtonIntegrator);

} // namespace yade
