// Brings YADE's pair objects up to date from PendularLoop's table at every sync point.
#pragma once

#include <core/GlobalEngine.hpp>

namespace yade {

class PeriodicEngine;
class InsertionSortCollider;
class Scene;

namespace pendular {
	// The scene's InsertionSortCollider (nullptr: none, or another collider).
	const InsertionSortCollider* sortCollider(const Scene& scene);
	// How often the collider has run (its numAction): what the pair table and the
	// integrator's bounds were read at. Another collider counts as running every step.
	long colliderRuns(const Scene& scene);
}

class PendularSync : public GlobalEngine {
	bool willRun(const PeriodicEngine& e) const;
	bool syncPoint(size_t self) const;

public:
	void action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(PendularSync, GlobalEngine,
		R"""(The sync points of :yref:`PendularLoop`, whose table holds the pairs' state between them: at the end of a step, it writes the table into YADE's ScGeom and CapillaryHertzPhys objects (``PendularLoop.sync()``), and :yref:`SphereNewtonIntegrator`'s bodies into their ``State``, when anything after it may look at them:

* a :yref:`PeriodicEngine` later in ``O.engines`` runs this step (a :yref:`PyRunner`: the recorder, snapshots, the liquid rescaling, a user's own), judged without changing its counters;
* the run stops after this step: the last step of ``O.run(n)`` or of ``stopAtTime``, a step that set ``stopAtIter`` (a fault, a bad material), an ``O.step()``, or a pause (``O.pause()``: the flow stops looping).

* every step of a run without an end (``O.run()`` without a number of steps, or the GUI's start), which a pause may stop between two steps, where no engine sees it.

Place it after :yref:`NewtonIntegrator` and the guard, before the Python engines (``yade_scripts.scene.engines`` does). ``syncs`` counts what it did. While ``O.run(n)`` goes on in the background, Python reads the pairs (and the bodies' states) of the last sync point; paused before its end, ``PendularLoop.sync()`` brings them up to date.)""",
		((long,syncs,0,(Attr::readonly|Attr::noSave),"Sync points met (steps it wrote the table back in)."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(PendularSync);

} // namespace yade
