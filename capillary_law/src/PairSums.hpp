// Sums over the real pairs of a scene, in parallel, and the kinetic stress: what the shear
// servo (control) and the shear measurements both compute from the same pairs.
#pragma once

#include <core/Scene.hpp>
#include <core/State.hpp>
#include <pkg/common/NormShearPhys.hpp>

#include <vector>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {
namespace pairsums {

	// f (x) (x1 - x2) for the force f on body 2: YADE's tension-positive sign.
	struct PairTerm {
		Vector3r            branch; // x2 - x1 across the periodic boundary
		const Interaction*  I;
		const NormShearPhys* phys;
	};

	// Sum f(acc, pair) over the real NormShearPhys pairs, in parallel with one accumulator
	// per thread (Acc: value-initialised, +=); dynamic_cast only when the phys class
	// changes (it costs as much as the rest of the loop).
	template <class Acc, class F> Acc reduceRealPairs(const Scene* scene, F&& f)
	{
		const bool  per    = scene->isPeriodic;
		const auto& bodies = *scene->bodies;
		auto&       intrs  = *scene->interactions;
		const long  n      = long(intrs.size());
#ifdef YADE_OPENMP
		std::vector<Acc> partial(omp_get_max_threads());
#pragma omp parallel
		{
			Acc& acc = partial[omp_get_thread_num()];
#else
		std::vector<Acc> partial(1);
		{
			Acc& acc = partial[0];
#endif
			int  lastType = -1;
			bool lastOk   = false;
#ifdef YADE_OPENMP
#pragma omp for schedule(static)
#endif
			for (long j = 0; j < n; ++j) {
				const Interaction* I = intrs[j].get();
				if (!I->isReal()) continue;
				const int type = I->phys->getClassIndex();
				if (type != lastType) {
					lastType = type;
					lastOk   = dynamic_cast<const NormShearPhys*>(I->phys.get()) != nullptr;
				}
				if (!lastOk) continue;
				Vector3r branch = bodies[I->getId2()]->state->pos - bodies[I->getId1()]->state->pos;
				if (per) branch += scene->cell->intrShiftPos(I->cellDist);
				f(acc, PairTerm { branch, I, static_cast<const NormShearPhys*>(I->phys.get()) });
			}
		}
		Acc total {};
		for (const auto& p : partial)
			total += p;
		return total;
	}

	struct Tensor {
		Matrix3r m = Matrix3r::Zero();
		Tensor&  operator+=(const Tensor& o)
		{
			m += o.m;
			return *this;
		}
	};

	inline Matrix3r outer(const Vector3r& f, const Vector3r& branch) { return -f * branch.transpose(); }

	// One pair's share of what the shear servo sums (into Acc: contact, k, c): its contact
	// stress f (x) b, and its stiffness kn and dashpot ``damping`` against an affine D_22,
	// each weighted by the arm (n_2 b_2)^2. The one statement of the term: SimpleShearServo's
	// own pass and PendularLoop's (which sums it for the servo) both add it here.
	template <class Acc> inline void addServoTerm(Acc& acc, const Vector3r& force, const Vector3r& branch, Real kn, Real damping)
	{
		acc.contact += outer(force, branch);
		const Real b2   = branch[1] * branch[1];
		const Real arm2 = b2 * b2 / branch.squaredNorm(); // (n_2 b_2)^2
		acc.k += kn * arm2;
		acc.c += damping * arm2;
	}

	// Kinetic stress - sum m v' v' / Omega, v' the fluctuation about the mean field L x
	// (L the cell's previous velocity gradient), tension positive. ``each(add)`` calls
	// add(mass, pos, vel) once per body in id order: from State (below) or from
	// SphereNewtonIntegrator's own copy of the bodies, the same numbers either way.
	template <class Each> Matrix3r kineticStressOf(const Scene* scene, Each&& each)
	{
		Matrix3r        s = Matrix3r::Zero();
		const Matrix3r& L = scene->cell->prevVelGrad;
		each([&](Real mass, const Vector3r& pos, const Vector3r& vel) {
			const Vector3r v = scene->cell->bodyFluctuationVel(pos, vel, L);
			s -= mass * v * v.transpose();
		});
		return s / scene->cell->getVolume();
	}

	inline Matrix3r kineticStress(const Scene* scene)
	{
		return kineticStressOf(scene, [scene](auto&& add) {
			for (const auto& b : *scene->bodies)
				if (b && !b->isClumpMember()) add(b->state->mass, b->state->pos, b->state->vel);
		});
	}

} // namespace pairsums
} // namespace yade
