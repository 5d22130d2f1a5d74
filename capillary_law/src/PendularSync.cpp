#include "PendularSync.hpp"
#include "BridgeForceModels.hpp"
#include "PendularLoop.hpp"
#include "SphereNewtonIntegrator.hpp"

#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <pkg/common/InsertionSortCollider.hpp>
#include <pkg/common/PeriodicEngines.hpp>

namespace yade {

YADE_PLUGIN((PendularSync));

const InsertionSortCollider* pendular::sortCollider(const Scene& scene)
{
	for (const auto& e : scene.engines)
		if (const auto* c = dynamic_cast<const InsertionSortCollider*>(e.get())) return c;
	return nullptr;
}

long pendular::colliderRuns(const Scene& scene)
{
	const auto* c = sortCollider(scene);
	return c ? c->numAction : scene.iter;
}

bool PendularSync::willRun(const PeriodicEngine& e) const
{
	// PeriodicEngine::isActivated without its side effects, a little early for wall-clock periods.
	if (e.dead) return false;
	const Real realNow = PeriodicEngine::getClock() + 0.05, virtNow = scene->time;
	const long iterNow = scene->iter;
	if (e.firstIterRun > 0 && e.nDone == 0) return e.firstIterRun == iterNow;
	const long nDone = iterNow < e.iterLast ? 0 : e.nDone;
	if ((e.nDo < 0 || nDone < e.nDo)
	    && ((e.virtPeriod > 0 && virtNow - e.virtLast >= e.virtPeriod) || (e.realPeriod > 0 && realNow - e.realLast >= e.realPeriod)
	        || (e.iterPeriod > 0 && iterNow - e.iterLast >= e.iterPeriod)))
		return true;
	return nDone == 0 && e.initRun;
}

bool PendularSync::syncPoint(size_t self) const
{
	if (!Omega::instance().isRunning()) return true; // O.step(), or a pause asked for
	// A run without an end (O.run() from the shell) may be paused between two steps, where
	// no engine sees it: its pairs are written back every step.
	if (scene->stopAtIter <= 0 && scene->stopAtTime <= 0) return true;
	if (scene->stopAtIter > 0 && scene->iter + 1 >= scene->stopAtIter) return true;
	if (scene->stopAtTime > 0 && scene->time + scene->dt >= scene->stopAtTime) return true;
	for (size_t k = self + 1; k < scene->engines.size(); k++)
		if (const auto* p = dynamic_cast<const PeriodicEngine*>(scene->engines[k].get()))
			if (willRun(*p)) return true;
	return false;
}

void PendularSync::action()
{
	PendularLoop*           loop   = nullptr;
	SphereNewtonIntegrator* newton = nullptr;
	size_t                  self   = 0;
	for (size_t k = 0; k < scene->engines.size(); k++) {
		Engine* e = scene->engines[k].get();
		if (e == this) self = k;
		if (!loop) loop = dynamic_cast<PendularLoop*>(e);
		if (!newton) newton = dynamic_cast<SphereNewtonIntegrator*>(e);
	}
	if (!syncPoint(self)) return;
	if (newton) newton->writeBack(); // the bodies' State, for what runs after this point
	pendular::noteSyncPoint();
	if (!loop) return;
	loop->sync();
	++syncs;
}

} // namespace yade
