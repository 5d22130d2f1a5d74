// The interaction loop of this package's scenes: the pairs in a table of flat arrays, one
// pass per step (geometry, law, force sums and the servo's stress sums).
#pragma once

#include <core/GlobalEngine.hpp>
#include <pkg/dem/Ig2_Sphere_Sphere_ScGeom.hpp>

#include "PendularPairLaw.hpp"
#include "PendularCapillary.hpp"

namespace yade {

class SimpleShearServo;
class SphereNewtonIntegrator;

// The sums over the real pairs the shear servo needs (tension positive, not divided by the
// volume): the contact stress, and the affine elastic and viscous answers to D_22.
struct ServoPairSums {
	Matrix3r contact = Matrix3r::Zero();
	Real     k = 0, c = 0;
	long     iter = -1; // the step they were summed in (-1: never)
};

class PendularLoop : public GlobalEngine {
	// The table (PairTable.hpp): one entry per pair of the container, in its order; the
	// real pairs' states in one of the two arrays (a dry table carries no bridge state).
	std::vector<pendular::TableEntry>                 entries;
	std::vector<pendular::DryPairState>               dryStates;
	std::vector<pendular::WetPairState>               wetStates;
	pendular::PairClasses<pendular::DryPairClass>     dryClasses;
	pendular::PairClasses<pendular::WetPairClass>     wetClasses;
	std::vector<const Interaction*>                   owners; // the interaction each state slot belongs to
	bool                                              wetTable = false;
	bool                                reloadRequested = true;
	// What the table was built from: when the collider has run or the container changed since,
	// it is rebuilt (carrying the real pairs' states by identity).
	const Scene* builtScene        = nullptr;
	long         builtColliderRuns = -1, builtEdits = -1;
	size_t       builtPairs = 0, builtBodies = 0;
	long         steppedIter = -1;   // the last step the loop ran
	long         syncedIter  = -1;   // the step whose states the objects hold
	long         syncs = 0, rebuilds = 0;
	// The bodies as this step gathered them, and as SphereNewtonIntegrator left them for the
	// next step (valid for step ``nextBodiesIter`` when no sync point came between).
	std::vector<pendular::BodySlot> bodies, nextBodies;
	long                            nextBodiesIter = -1, nextBodiesEpoch = -1;
	bool                            refreshNext    = true; // nextBodies' kinds and radii are older than the last gather
	bool                            syncEngine     = false; // a PendularSync is in O.engines
	// The potential pairs' distance checks, skipped while no two bodies can have closed a pair's
	// gap: each step's reach is the largest distance a body has moved from reachFrom, the
	// positions at the last table rebuild or sync point (Python may change radii there).
	std::vector<Vector3r> reachFrom;
	long                  reachRebuilds = -1, reachEpoch = -1;
	Real                  reach();
	// Each thread's sums of the pairs' forces and torques, by body id (the ForceContainer's
	// addForce writes shared words that two threads calling it for every pair keep pulling from
	// each other's cache). SphereNewtonIntegrator integrates with them directly; they reach the
	// ForceContainer once per body at the next sync point, or at once for another integrator.
	struct alignas(64) ThreadSums {
		std::vector<Vector3r> force, torque;
		ServoPairSums         servo;
	};
	std::vector<ThreadSums>  sums;
	bool                     forcesPending = false;   // this step's sums are not in the ForceContainer yet
	SphereNewtonIntegrator*  consumer      = nullptr; // the integrator that may take the sums directly
	void gatherBodies();
	void prepareSums(size_t bodies);
	static void zeroSums(ThreadSums& mine);
	void handOverSums();
	bool tableCurrent() const;
	void rebuild();
	template <class S, class C> void rebuildWith(std::vector<S>& states, pendular::PairClasses<C>& classes, bool carry);
	template <class S, class C> void step(std::vector<S>& states, pendular::PairClasses<C>& classes);
	template <class S> void          writeBackAll(const std::vector<S>& states);
	SimpleShearServo*       servoToFeed() const;

public:
	ServoPairSums servoSums; // of the last step the servo updated in
	// The step's pair forces and torques on a body, the threads' sums added in thread order (as
	// the ForceContainer adds its threads'): what SphereNewtonIntegrator integrates with.
	Vector3r pairForce(size_t id) const
	{
		Vector3r f = sums[0].force[id];
		for (size_t k = 1; k < sums.size(); k++)
			f += sums[k].force[id];
		return f;
	}
	Vector3r pairTorque(size_t id) const
	{
		Vector3r t = sums[0].torque[id];
		for (size_t k = 1; k < sums.size(); k++)
			t += sums[k].torque[id];
		return t;
	}
	bool forcesNotHandedOver() const { return forcesPending && steppedIter == scene->iter; }
	// The sums into the ForceContainer, if this step's are not there yet (O.forces, an integrator that reads it).
	void handOverPending();
	// Where SphereNewtonIntegrator writes the bodies it moved, for the next step (nullptr: the
	// loop gathers them itself), and its note that it did.
	pendular::BodySlot* bodiesToFill(size_t n);
	void                bodiesFilled() { nextBodiesIter = scene->iter + 1, nextBodiesEpoch = pendular::syncEpoch(); }
	void          action() override;
	// Write the table's pair states into YADE's objects (ScGeom, CapillaryHertzPhys), once per
	// step at most; PendularSync calls it at the sync points.
	void sync();
	// Read the table from YADE's objects at the next step (after Python edited pairs).
	void reload() { reloadRequested = true; }
	long                 bytesPerPair() const;
	bool                 lanesAvailable() const;
	boost::python::object tableState(Body::id_t id1, Body::id_t id2) const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(PendularLoop, GlobalEngine,
		R"""(What :yref:`InteractionLoop` does with the functors ``[Ig2_Sphere_Sphere_ScGeom], [Ip2_FrictMat_FrictMat_CapillaryHertzPhys], [Law2_ScGeom_CapillaryHertzPhys_Pendular]``, for scenes of spheres only, on a table of the pairs in flat arrays.

The table holds every pair of the interaction container, in its order: ids, periodic image, and for each real pair its constants and state (contact and tangential force, stiffness, bridge, ages, last geometry; a dry scene's table has no bridge state). Body positions, velocities, spins and radii are gathered once per step. One pass per step does the distance check of the potential pairs (not of those found apart by more than the bodies have moved since: ``skippedChecks``), the geometry of the real ones (Ig2_Sphere_Sphere_ScGeom's arithmetic, from the gathered arrays), the law (the same template as :yref:`Law2_ScGeom_CapillaryHertzPhys_Pendular`'s), each thread's force sums per body and, on the steps the :yref:`SimpleShearServo` updates in, its stress sums. On one thread the numbers are those of the generic loop, bit for bit; on more, the same to the rounding of the sums' order.

Pairs are created and ended on YADE's objects as the generic loop does (the functors make a new pair's geometry and physics; an ended pair is erased), so the collider's view and ``isReal`` stay right. Between two sync points no step touches a real pair's ScGeom or CapillaryHertzPhys: :yref:`PendularSync` (last before the Python engines) writes the table into them before any Python engine runs, when ``O.run(n)`` ends, at a pause or an ``O.step()``, and when the run stops on a fault; ``sync()`` does it by hand. While a run goes on in the background (``O.run()`` without waiting), Python reads the pairs as they were at the last sync point. The table is rebuilt from the container when the collider has run (real pairs keep their state, by identity) and read again from the objects after ``O.load``, after the liquid is changed (``Ip2...updateLiquid``) and after ``reload()``.

``yade_scripts.pendular.contact_engines`` builds it for the package's scenes (``loop='fast'``, the default), and the generic loop on request (``loop='generic'``) or for a scene that already holds a body that is not a sphere. Such a body added later, or a material the physics functor does not take, stops the step with an error naming it.)""",
		((shared_ptr<Ig2_Sphere_Sphere_ScGeom>,geomFunctor,new Ig2_Sphere_Sphere_ScGeom,,"Geometry functor (its ``interactionDetectionFactor`` and ``avoidGranularRatcheting`` apply)."))
		((shared_ptr<Ip2_FrictMat_FrictMat_CapillaryHertzPhys>,physFunctor,new Ip2_FrictMat_FrictMat_CapillaryHertzPhys,,"Physics functor (the liquid)."))
		((shared_ptr<Law2_ScGeom_CapillaryHertzPhys_Pendular>,lawFunctor,new Law2_ScGeom_CapillaryHertzPhys_Pendular,,"Contact law."))
		((bool,lanes,true,Attr::noSave,"Four persisting contacts at a time (their geometry and law in AVX2 lanes, ``PairLanes.hpp``) where the CPU has AVX2 (``lanesAvailable``), the geometry functor avoids granular ratcheting and energy is not tracked; every other pair one at a time. The numbers are the same bit for bit; ``make bench-lanes`` measured the kernel at about 1.8x one pair at a time. False: every pair one at a time. Not saved: a checkpoint loads with the plugins before it, and a run takes the lanes the machine it goes on has."))
		((long,laneContacts,0,(Attr::readonly|Attr::noSave),"Contacts the last step computed in lanes (0 with ``lanes`` off or not available here)."))
		((long,skippedChecks,0,(Attr::readonly|Attr::noSave),"Potential pairs whose distance check the last step skipped: found apart, within the cell, by more than twice the largest distance a body has moved since (counted from the last table rebuild or sync point), they cannot have come within reach. Skipping changes no number. Always 0 without a :yref:`PendularSync` (nothing then marks where Python may have changed radii or bodies)."))
		((int,threads,0,Attr::noSave,"OpenMP threads of every parallel region of the step from this engine on (and, set through the simulation's own thread at each step, of the next steps'); 0: OpenMP's default (``OMP_NUM_THREADS``). ``yade_scripts.threads.fit_to_idle_cores`` lowers it when fewer cores are idle: a parallel region ends in a barrier, which waits for a thread the busy core does not run. Not saved: a run fits it to the machine it goes on.")),
		/*ctor*/,
		.def("sync", &PendularLoop::sync, "Write the table's pair states into YADE's interaction objects now (done by :yref:`PendularSync` at every sync point).")
		.def("reload", &PendularLoop::reload, "Read the pairs from YADE's objects again at the next step: after editing pair objects by hand between steps.")
		.def("tableState", &PendularLoop::tableState, (boost::python::arg("id1"), boost::python::arg("id2")), "What the table holds of the real pair (id1, id2), as a dict (normal, shearForce, normalForce, fElastic, fViscous, fCap, isContact, bridge, contactStart, bridgeStart); None when the table holds no such real pair. For checking that YADE's objects read the same after a sync.")
		.add_property("lanesAvailable", &PendularLoop::lanesAvailable, "Whether this machine runs ``lanes`` (x86-64 with AVX2, YADE built with double precision).")
		.add_property("syncs", &PendularLoop::syncCount, "Number of syncs so far.")
		.add_property("rebuilds", &PendularLoop::rebuildCount, "Number of table rebuilds so far.")
		.add_property("bytesPerPair", &PendularLoop::bytesPerPair, "Table bytes per pair (entries and real pairs' states, over the pairs).")
		.add_property("stateBytes", &PendularLoop::stateBytes, "Bytes of one real pair's state in this table (dry or wet).")
	);
	// clang-format on
	long syncCount() const { return syncs; }
	long stateBytes() const { return long(wetTable ? sizeof(pendular::WetPairState) : sizeof(pendular::DryPairState)); }
	long rebuildCount() const { return rebuilds; }
};
REGISTER_SERIALIZABLE(PendularLoop);

} // namespace yade
