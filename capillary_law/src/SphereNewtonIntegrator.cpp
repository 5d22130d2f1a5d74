#include "SphereNewtonIntegrator.hpp"
#include "PendularLoop.hpp"
#include "PendularSync.hpp"

#include <core/Scene.hpp>

#include <algorithm>

namespace yade {

YADE_PLUGIN((SphereNewtonIntegrator));
CREATE_LOGGER(SphereNewtonIntegrator);

namespace {
	bool finite(const Vector3r& v) { return math::isfinite(v[0]) && math::isfinite(v[1]) && math::isfinite(v[2]); }
}

bool SphereNewtonIntegrator::leanSettings() const
{
	return scene->isPeriodic && damping == 0 && !scene->trackEnergy && !densityScaling && mask <= 0 && !scene->bodies->useRedirection;
}

bool SphereNewtonIntegrator::takesLoopSums() const
{
	return leanSettings() && checkedEpoch == pendular::syncEpoch() && checkedCount == long(scene->bodies->size());
}

bool SphereNewtonIntegrator::leanBodies()
{
	const auto& bodies = *scene->bodies;
	const long  n      = bodies.size();
	bool        synced = false; // a PendularSync counts the sync points: between two, the bodies did not change
	for (const auto& e : scene->engines)
		synced = synced || dynamic_cast<const PendularSync*>(e.get());
	if (synced && checkedEpoch == pendular::syncEpoch() && checkedCount == n) return true;
	// Bodies the lean path takes: free standalone spheres (a null slot is skipped, as NewtonIntegrator skips it).
	bool other = false;
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static) reduction(|| : other)
#endif
	for (long id = 0; id < n; id++) {
		const Body* b = bodies[id].get();
		if (b && (!b->isStandalone() || b->isAspherical() || b->state->blockedDOFs != State::DOF_NONE)) other = true;
	}
	checkedEpoch = other ? -1 : pendular::syncEpoch();
	checkedCount = other ? -1 : n;
	return !other;
}

void SphereNewtonIntegrator::action()
{
	if (!leanSettings()) {
		for (const auto& e : scene->engines)
			if (auto* loop = dynamic_cast<PendularLoop*>(e.get())) loop->handOverPending();
		NewtonIntegrator::action();
		return;
	}
	const auto& bodies = *scene->bodies;
	const long  n      = bodies.size();
	PendularLoop* loop = nullptr;
	for (const auto& e : scene->engines)
		if ((loop = dynamic_cast<PendularLoop*>(e.get()))) break;
	if (!leanBodies()) {
		if (loop) loop->handOverPending(); // NewtonIntegrator reads the ForceContainer
		NewtonIntegrator::action();
		return;
	}
	// This step's pair forces straight from the loop's sums, when it left them there.
	const bool          fromLoop = loop && loop->forcesNotHandedOver();
	pendular::BodySlot* next     = loop ? loop->bodiesToFill(n) : nullptr;
	// As NewtonIntegrator::action, for these bodies and settings.
	scene->forces.sync();
	if (warnNoForceReset && scene->forces.lastReset < scene->iter)
		LOG_WARN("O.forces last reset in step " << scene->forces.lastReset << ", while the current step is " << scene->iter
		                                        << ". Did you forget to include ForceResetter in O.engines?");
	const Real& dt   = scene->dt;
	Cell&       cell = *scene->cell;
	if (cell.velGradChanged || cell.nextVelGrad != Matrix3r::Zero()) {
		cell.velGrad        = cell.nextVelGrad;
		cell.velGradChanged = 0;
		cell.nextVelGrad    = Matrix3r::Zero();
	}
	const int      homoDeform = cell.homoDeform;
	const Matrix3r dVelGrad   = cell.velGrad - prevVelGrad;
	const Matrix3r R          = .5 * (dVelGrad - dVelGrad.transpose());
	const Vector3r dSpin      = Vector3r(-R(1, 2), R(0, 2), -R(0, 1));
	// The cell's own motion counts as the fastest body's, so that the collider runs when only the cell moves.
	Real maxV = ((prevCellSize != cell.getSize()) && !math::isnan(prevCellSize[0])) ? (prevCellSize - cell.getSize()).squaredNorm() / pow(dt, 2) : 0;
	long firstBad = n;
	auto& forces  = scene->forces;
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static) reduction(max : maxV) reduction(min : firstBad)
#endif
	for (long id = 0; id < n; id++) {
		const Body* b = bodies[id].get();
		if (!b) continue;
		State*   state = b->state.get();
		Vector3r f = forces.getForce(id), m = forces.getTorque(id);
		if (fromLoop) { // the pair forces, then what other engines put into the ForceContainer
			const Vector3r other = f, otherTorque = m;
			f = loop->pairForce(id);
			m = loop->pairTorque(id);
			if (other != Vector3r::Zero()) f += other;
			if (otherTorque != Vector3r::Zero()) m += otherTorque;
		}
		Vector3r linAccel = f / state->mass + gravity;
		if (homoDeform > 1) linAccel += prevVelGrad * state->vel; // the convective term
		state->vel += dt * linAccel;
		const Vector3r angAccel = m.cwiseQuotient(state->inertia);
		state->angVel += dt * angAccel;
		// leap-frog translation, with the change of the mean flow
		if (homoDeform) {
			const Vector3r dVel = dVelGrad * state->pos;
			state->vel += dVel;
		}
		state->pos += state->vel * dt;
		// leap-frog rotation of a sphere, with the change of the mean spin
		if (homoDeform) state->angVel += dSpin;
		const Real angle2 = state->angVel.squaredNorm();
		if (angle2 != 0) {
			const Real        angle = sqrt(angle2);
			const Quaternionr q(AngleAxisr(angle * dt, state->angVel / angle));
			state->ori = q * state->ori;
		}
		state->ori.normalize();
		// what the collider reads: 2 when the body left its bound's sweep, else 0.5
		if (b->bound) {
			const Vector3r disp    = state->pos - b->bound->refPos;
			const Real     maxDisp = math::max(math::abs(disp[0]), math::max(math::abs(disp[1]), math::abs(disp[2])));
			maxV                   = math::max(maxV, (!maxDisp || maxDisp < b->bound->sweepLength) ? Real(0.5) : Real(2));
		}
		if (!(finite(state->pos) && finite(state->vel) && finite(state->angVel))) firstBad = std::min(firstBad, id);
		if (next) {
			next[id].position        = state->pos;
			next[id].velocity        = state->vel;
			next[id].angularVelocity = state->angVel;
		}
	}
	if (next) loop->bodiesFilled();
	maxVelocitySq = maxV;
	prevCellSize  = cell.getSize();
	prevVelGrad = cell.prevVelGrad = cell.velGrad;
	finiteCheckedIter              = scene->iter;
	firstNonFinite                 = firstBad < n ? firstBad : -1;
	++leanSteps;
}

} // namespace yade
