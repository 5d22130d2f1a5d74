#include "PendularLoop.hpp"

#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>

#include <stdexcept>

namespace yade {

YADE_PLUGIN((PendularLoop));

void PendularLoop::gatherSpheres()
{
	const auto& bodies = *scene->bodies;
	const auto  sphere = Sphere::getClassIndexStatic();
	spheres.resize(bodies.size());
	for (size_t id = 0; id < bodies.size(); id++) {
		const Body* b = bodies[id].get();
		SphereSlot& s = spheres[id];
		s.kind        = !b ? SphereSlot::missing : !b->shape ? SphereSlot::shapeless : b->shape->getClassIndex() != sphere ? SphereSlot::other : SphereSlot::sphere;
		if (s.kind != SphereSlot::sphere) continue;
		s.position = b->state->se3.position;
		s.radius   = static_cast<const Sphere*>(b->shape.get())->radius;
	}
}

void PendularLoop::action()
{
	if (!geomFunctor || !physFunctor || !lawFunctor) throw std::invalid_argument("PendularLoop needs geomFunctor, physFunctor and lawFunctor");
	geomFunctor->scene = physFunctor->scene = lawFunctor->scene = scene;
	Ig2_Sphere_Sphere_ScGeom&                 geom = *geomFunctor;
	Ip2_FrictMat_FrictMat_CapillaryHertzPhys& phys = *physFunctor;
	Law2_ScGeom_CapillaryHertzPhys_Pendular&  law  = *lawFunctor;
	const Matrix3r cellHsize = scene->isPeriodic ? scene->cell->hSize : Matrix3r::Zero();
	// As InteractionLoop: potential interactions the collider no longer saw are left alone.
	const bool  removeUnseen = scene->interactions->iterColliderLastRun >= 0 && scene->interactions->iterColliderLastRun == scene->iter;
	const auto& intrs        = *scene->interactions;
	const long  size         = scene->interactions->size();
	const Real  detection    = geom.interactionDetectionFactor;
	// Most pairs are potential ones (the collider's Verlet range): their distance check reads
	// positions and radii from one compact array instead of four objects per body.
	gatherSpheres();
	std::string badBody;
	constexpr long prefetchAhead = 16;
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(guided)
#endif
	for (long i = 0; i < size; i++) {
		// The pair objects lie scattered in memory: ask for the fields read below well ahead.
		if (i + prefetchAhead < size) {
			const Interaction* next = intrs[i + prefetchAhead].get();
			__builtin_prefetch(&next->getId1());
			__builtin_prefetch(&next->cellDist);
		}
		const shared_ptr<Interaction>& I = intrs[i];
		if (removeUnseen && !I->isReal() && I->iterLastSeen < scene->iter) continue;
		const Body::id_t  id1 = I->getId1(), id2 = I->getId2();
		const SphereSlot &s1 = spheres[id1], &s2 = spheres[id2];
		if (s1.kind == SphereSlot::missing || s2.kind == SphereSlot::missing) {
			scene->interactions->requestErase(I);
			continue;
		}
		if (s1.kind == SphereSlot::shapeless || s2.kind == SphereSlot::shapeless) continue;
		if (s1.kind == SphereSlot::other || s2.kind == SphereSlot::other) {
			const auto& b = Body::byId(s1.kind == SphereSlot::other ? id1 : id2, scene);
#ifdef YADE_OPENMP
#pragma omp critical(pendularLoopBadBody)
#endif
			badBody = "PendularLoop handles spheres only: body " + std::to_string(b->id) + " is a " + b->shape->getClassName()
			        + " (use the generic InteractionLoop)";
			continue;
		}
		const Vector3r shift2  = cellHsize * I->cellDist.cast<Real>();
		const bool     wasReal = I->isReal();
		// The geometry functor's own test for a potential pair, in its arithmetic.
		if (!wasReal && math::pow(detection * (s1.radius + s2.radius), 2) - ((s2.position + shift2) - s1.position).squaredNorm() < 0) continue;
		const shared_ptr<Body>& b1 = Body::byId(id1, scene);
		const shared_ptr<Body>& b2 = Body::byId(id2, scene);
		if (!geom.Ig2_Sphere_Sphere_ScGeom::go(b1->shape, b2->shape, *b1->state, *b2->state, shift2, /*force*/ false, I)) {
			if (wasReal) scene->interactions->requestErase(I);
			continue;
		}
		phys.Ip2_FrictMat_FrictMat_CapillaryHertzPhys::go(b1->material, b2->material, I);
		if (!wasReal) I->iterMadeReal = scene->iter;
		if (!law.Law2_ScGeom_CapillaryHertzPhys_Pendular::go(I->geom, I->phys, I.get())) scene->interactions->requestErase(I);
	}
	if (!badBody.empty()) throw std::invalid_argument(badBody);
}

} // namespace yade
