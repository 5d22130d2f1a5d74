#include "PendularLoop.hpp"

#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>

#include <stdexcept>

#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

YADE_PLUGIN((PendularLoop));

void PendularLoop::gatherSpheres()
{
	const auto& bodies = *scene->bodies;
	const auto  sphere = Sphere::getClassIndexStatic();
	const long  n      = bodies.size();
	spheres.resize(n);
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static)
#endif
	for (long id = 0; id < n; id++) {
		const Body* b = bodies[id].get();
		SphereSlot& s = spheres[id];
		s.kind        = !b ? SphereSlot::missing : !b->shape ? SphereSlot::shapeless : b->shape->getClassIndex() != sphere ? SphereSlot::other : SphereSlot::sphere;
		if (s.kind != SphereSlot::sphere) continue;
		s.position = b->state->se3.position;
		s.radius   = static_cast<const Sphere*>(b->shape.get())->radius;
	}
}

void PendularLoop::prepareSums(size_t bodies)
{
#ifdef YADE_OPENMP
	sums.resize(omp_get_max_threads());
#else
	sums.resize(1);
#endif
	for (auto& t : sums) {
		t.force.assign(bodies, Vector3r::Zero());
		t.torque.assign(bodies, Vector3r::Zero());
		t.touched.assign(bodies, 0);
	}
}

void PendularLoop::handOverSums()
{
	const size_t bodies = spheres.size();
	for (size_t id = 0; id < bodies; id++) {
		bool     any = false;
		Vector3r f   = Vector3r::Zero(), t = Vector3r::Zero();
		for (const auto& s : sums) {
			if (!s.touched[id]) continue;
			f += s.force[id];
			t += s.torque[id];
			any = true;
		}
		if (!any) continue;
		scene->forces.addForce(id, f);
		scene->forces.addTorque(id, t);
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
	prepareSums(spheres.size());
	std::string badBody;
	constexpr long prefetchAhead = 16;
	const long     known         = spheres.size();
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
		const Body::id_t id1 = I->getId1(), id2 = I->getId2();
		if (id1 < 0 || id2 < 0 || id1 >= known || id2 >= known) {
			scene->interactions->requestErase(I);
			continue;
		}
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
		Law2_ScGeom_CapillaryHertzPhys_Pendular::PairForces out;
		if (!law.pairForces(static_cast<ScGeom*>(I->geom.get()), static_cast<CapillaryHertzPhys*>(I->phys.get()), I.get(), out)) {
			scene->interactions->requestErase(I);
			continue;
		}
#ifdef YADE_OPENMP
		ThreadSums& mine = sums[omp_get_thread_num()];
#else
		ThreadSums& mine = sums[0];
#endif
		mine.force[id1] += out.force;
		mine.force[id2] -= out.force;
		mine.touched[id1] = mine.touched[id2] = 1;
		if (out.torques) {
			mine.torque[id1] += out.torque1;
			mine.torque[id2] += out.torque2;
		}
	}
	if (!badBody.empty()) throw std::invalid_argument(badBody);
	handOverSums();
}

} // namespace yade
