#include "FiniteStateGuard.hpp"

#include <core/Scene.hpp>
#include <core/State.hpp>

#include <sstream>

namespace yade {

YADE_PLUGIN((FiniteStateGuard));

namespace {
	bool finite(const Vector3r& v) { return math::isfinite(v[0]) && math::isfinite(v[1]) && math::isfinite(v[2]); }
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
		for (const auto& b : *scene->bodies) {
			if (!what.str().empty()) break;
			if (!b) continue;
			const State& s = *b->state;
			const char*  bad = !finite(s.pos) ? "position" : !finite(s.vel) ? "velocity" : !finite(s.angVel) ? "angular velocity" : nullptr;
			if (bad) what << "body " << b->id << " " << bad << " (" << s.pos.transpose() << " / " << s.vel.transpose() << ")";
		}
		if (what.str().empty()) return;
		diverged = true;
		message  = "non-finite state at iteration " + std::to_string(scene->iter) + ": " + what.str();
	}
	scene->stopAtIter = scene->iter + 1;
}

} // namespace yade
