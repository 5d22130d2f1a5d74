#include "PendularLoop.hpp"

#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>

#include <chrono>
#include <stdexcept>

namespace yade {

YADE_PLUGIN((PendularLoop));

void PendularLoop::action()
{
	if (!geomFunctor || !physFunctor || !lawFunctor) throw std::invalid_argument("PendularLoop needs geomFunctor, physFunctor and lawFunctor");
	geomFunctor->scene = physFunctor->scene = lawFunctor->scene = scene;
	Ig2_Sphere_Sphere_ScGeom&                geom = *geomFunctor;
	Ip2_FrictMat_FrictMat_CapillaryHertzPhys& phys = *physFunctor;
	Law2_ScGeom_CapillaryHertzPhys_Pendular& law  = *lawFunctor;
	const Matrix3r cellHsize = scene->isPeriodic ? scene->cell->hSize : Matrix3r::Zero();
	// As InteractionLoop: potential interactions the collider no longer saw are left alone.
	const bool removeUnseen = scene->interactions->iterColliderLastRun >= 0 && scene->interactions->iterColliderLastRun == scene->iter;
	const auto& intrs        = *scene->interactions;
	const long  size         = scene->interactions->size();
	const auto  sphereIndex  = Sphere::getClassIndexStatic();
	std::string badBody;
	using Clock = std::chrono::steady_clock;
	const bool timed = timeFunctors;
	const auto loopStart = Clock::now();
	Real       tGeom = 0, tPhys = 0, tLaw = 0;
	const auto since = [](Clock::time_point& t) {
		const auto now = Clock::now();
		const Real s   = std::chrono::duration<Real>(now - t).count();
		t              = now;
		return s;
	};
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(guided) reduction(+ : tGeom, tPhys, tLaw)
#endif
	for (long i = 0; i < size; i++) {
		const shared_ptr<Interaction>& I = intrs[i];
		if (removeUnseen && !I->isReal() && I->iterLastSeen < scene->iter) continue;
		const shared_ptr<Body>& b1 = Body::byId(I->getId1(), scene);
		const shared_ptr<Body>& b2 = Body::byId(I->getId2(), scene);
		if (!b1 || !b2) {
			scene->interactions->requestErase(I);
			continue;
		}
		if (!b1->shape || !b2->shape) continue;
		if (b1->shape->getClassIndex() != sphereIndex || b2->shape->getClassIndex() != sphereIndex) {
#ifdef YADE_OPENMP
#pragma omp critical(pendularLoopBadBody)
#endif
			badBody = "PendularLoop handles spheres only: body " + std::to_string(b1->shape->getClassIndex() != sphereIndex ? b1->id : b2->id)
			        + " is a " + (b1->shape->getClassIndex() != sphereIndex ? b1->shape : b2->shape)->getClassName()
			        + " (use the generic InteractionLoop)";
			continue;
		}
		Clock::time_point t;
		if (timed) t = Clock::now();
		const bool wasReal = I->isReal();
		const bool made    = geom.Ig2_Sphere_Sphere_ScGeom::go(
                        b1->shape, b2->shape, *b1->state, *b2->state, cellHsize * I->cellDist.cast<Real>(), /*force*/ false, I);
		if (timed) tGeom += since(t);
		if (!made) {
			if (wasReal) scene->interactions->requestErase(I);
			continue;
		}
		phys.Ip2_FrictMat_FrictMat_CapillaryHertzPhys::go(b1->material, b2->material, I);
		if (timed) tPhys += since(t);
		if (!wasReal) I->iterMadeReal = scene->iter;
		if (!law.Law2_ScGeom_CapillaryHertzPhys_Pendular::go(I->geom, I->phys, I.get())) scene->interactions->requestErase(I);
		if (timed) tLaw += since(t);
	}
	if (timed) {
		functorTime += Vector3r(tGeom, tPhys, tLaw);
		loopTime += std::chrono::duration<Real>(Clock::now() - loopStart).count();
	}
	if (!badBody.empty()) throw std::invalid_argument(badBody);
}

} // namespace yade
