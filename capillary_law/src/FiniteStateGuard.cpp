#include "FiniteStateGuard.hpp"
#include "SphereNewtonIntegrator.hpp"

#include <core/Scene.hpp>
#include <core/State.hpp>

#include <algorithm>
#include <sstream>

namespace yade {

YADE_PLUGIN((FiniteStateGuard));

namespace {
	bool finite(const Vector3r& v) { return math::isfinite(v[0]) && math::isfinite(v[1]) && math::isfinite(v[2]); }
}

const SphereNewtonIntegrator* FiniteStateGuard::integratorCheck() const
{
	for (const auto& e : scene->engines)
		if (const auto* s = dynamic_cast<const SphereNewtonIntegrator*>(e.get()))
			return s->finiteCheckedIter == scene->iter ? s : nullptr;
	return nullptr;
}

void FiniteStateGuard::action()
{
	if (!diverged) {
		std::ostringstream what;
		if (scene->isPeriodic) {
			const Matrix3r& h = scene->cell->hSize;
			if (!(finite(h.col(0)) && finite(h.col(1)) && finite(h.col(2)) && h.determinant() > 0))
				what << "periodic cell hSize = " << h.row(0) << "; " << h.row(1) << "; " << h.row(2);
		}
		// The first body (by id) whose state is not finite: found by SphereNewtonIntegrator in
		// its own pass this step, or here, in parallel.
		const auto& bodies   = *scene->bodies;
		const long  n        = bodies.size();
		long        firstBad = n;
		const auto* lean     = integratorCheck();
		if (lean) firstBad = lean->firstNonFinite >= 0 ? lean->firstNonFinite : n;
		else {
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static) reduction(min : firstBad)
#endif
			for (long i = 0; i < n; i++) {
				const auto& b = bodies[i];
				if (!b) continue;
				const State& s = *b->state;
				if (!(finite(s.pos) && finite(s.vel) && finite(s.angVel))) firstBad = std::min(firstBad, i);
			}
		}
		if (what.str().empty() && firstBad < n) {
			const State& s   = *bodies[firstBad]->state;
			const char*  bad = !finite(s.pos) ? "position" : !finite(s.vel) ? "velocity" : "angular velocity";
			what << "body " << bodies[firstBad]->id << " " << bad << " (" << s.pos.transpose() << " / " << s.vel.transpose() << ")";
		}
		if (what.str().empty()) return;
		diverged = true;
		message  = "non-finite state at iteration " + std::to_string(scene->iter) + ": " + what.str();
	}
	scene->stopAtIter = scene->iter + 1;
}

} // namespace yade
