// Stops a run at the end of the step in which its state stops being finite.
#pragma once

#include <core/GlobalEngine.hpp>

namespace yade {

class SphereNewtonIntegrator;

class FiniteStateGuard : public GlobalEngine {
	const SphereNewtonIntegrator* integratorCheck() const;

public:
	void action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(FiniteStateGuard, GlobalEngine,
		R"""(Stop the run at the end of the step in which a body's position, velocity or angular velocity, or the periodic cell, stops being finite (or the cell's volume stops being positive), and say what diverged in ``message``.

Place it right after :yref:`NewtonIntegrator`: a non-finite position left for the next step reaches the collider, whose bounds then fail an assertion that aborts YADE, so no file would say what happened. Checking every body every step costs a few microseconds per thousand bodies, well under 1% of a step of this package's scenes; after a :yref:`SphereNewtonIntegrator`, which checks the bodies in its own pass, the guard reads its result instead. Once ``diverged``, every further step stops again at its end: the state is not valid to go on from.)""",
		((bool,diverged,false,Attr::readonly,"True once a non-finite state was found."))
		((std::string,message,"",Attr::readonly,"What diverged first, and at which iteration."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(FiniteStateGuard);

} // namespace yade
