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
	// The bodies' motion and constants in one contiguous array, which the lean step reads and
	// writes. They are read from State only when something else may have written State (a
	// sync point, where Python may run; a step on NewtonIntegrator's path; a body count
	// change; a load), and the bounds' reference positions again after each collider run.
	// State is written back (``writeBack``) at every sync point, before a step the collider
	// runs in, on a non-finite state and before NewtonIntegrator's path; in between it lags,
	// unless an engine this integrator does not know is in O.engines (then every step).
	struct Slot {
		Vector3r    pos, vel, angVel, inertia, refPos;
		Quaternionr ori;
		Real        mass  = 0, sweepLength = 0;
		State*      state = nullptr; // null: an empty body slot
		bool        bound = false;
	};
	std::vector<Slot> slots;
	long              slotsIter = -1, slotsEpoch = -1, slotsColliderRuns = -1;
	bool              stateBehind = false; // State lags the slots
	bool              syncEngine() const;
	bool              trustsSlots() const;
	bool              colliderMayRun(Real maxV) const;
	void              loadSlots(bool trusted, long colliderRuns);

public:
	void action() override;
	// State brought up to date from the slots, where it lags (PendularSync at every sync point).
	void writeBack();
	// One body's State from its slot, where State lags (a new pair's geometry reads it).
	void writeBackBody(Body::id_t id)
	{
		if (!stateBehind || id < 0 || size_t(id) >= slots.size() || !slots[id].state) return;
		const Slot& s      = slots[id];
		State&      st     = *s.state;
		st.se3.position    = s.pos;
		st.se3.orientation = s.ori;
		st.vel             = s.vel;
		st.angVel          = s.angVel;
	}
	// The kinetic stress (pairsums::kineticStress) from the slots where State lags them; false
	// where State is current (then read it there).
	bool kineticStress(Matrix3r& out) const;
	// Whether this step it integrates with PendularLoop's pair sums itself (lean settings, and
	// bodies already checked since the last sync point): the loop then leaves the ForceContainer be.
	bool takesLoopSums() const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(SphereNewtonIntegrator, NewtonIntegrator,
		R"""(:yref:`NewtonIntegrator` for a periodic cell of free spheres, in one parallel pass with OpenMP reductions: the same arithmetic, per body, as NewtonIntegrator's leap-frog with the mean-flow terms of ``Cell.homoDeform`` (the change of the velocity gradient since the previous step, its spin, the convective term) and the cell's velocity-gradient history (``prevVelGrad``, ``Cell.prevVelGrad``), so that the numbers are NewtonIntegrator's bit for bit. It gives the collider the same ``maxVelocitySq`` (the bounds' displacement flags), without NewtonIntegrator's per-thread maxima (adjacent doubles every thread writes for every body, which two threads keep pulling from each other's cache). It also checks that every body's state is finite, for :yref:`FiniteStateGuard` (which then skips its own pass).

With a :yref:`PendularLoop` (and its :yref:`PendularSync`) it also writes the moved bodies into the loop's gathered arrays, which the loop then reads at the next step instead of gathering them. It keeps the bodies' motion in its own contiguous array and writes the bodies' ``State`` only where something may read it: at every sync point of :yref:`PendularSync` (before any Python engine runs, at the end of ``O.run(n)``, at a pause, an ``O.step()``, a fault), before a step in which the collider runs, and on a non-finite state; so ``O.bodies[i].state`` reads right wherever Python runs. In a scene with an engine it does not know (other than ForceResetter, a collider, PendularLoop, InteractionLoop, SimpleShearServo, FiniteStateGuard, PendularSync, and Python engines after PendularSync), it writes ``State`` every step. What it does not do falls back to NewtonIntegrator itself for the step: Cundall damping (``damping`` > 0), energy tracking, density scaling, a ``mask``, an aperiodic scene, or any body that is a clump or clump member, is aspherical or has blocked degrees of freedom.)""",
		((long,leanSteps,0,(Attr::readonly|Attr::noSave),"Steps integrated on the lean path (the others fell back to NewtonIntegrator)."))
		((long,staleColliderRuns,0,(Attr::readonly|Attr::noSave),"Collider runs that found ``State`` behind this integrator's slots (it predicts each run and writes ``State`` first): 0 unless that prediction missed one."))
		((long,finiteCheckedIter,-1,(Attr::readonly|Attr::noSave|Attr::hidden),"Step whose bodies were checked for finite state."))
		((long,firstNonFinite,-1,(Attr::readonly|Attr::noSave|Attr::hidden),"Id of the first body whose state was not finite in that step (-1: none)."))
	);
	// clang-format on
	DECLARE_LOGGER;
};
REGISTER_SERIALIZABLE(SphereNewtonIntegrator);

} // namespace yade
