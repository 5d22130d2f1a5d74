#include "SphereNewtonIntegrator.hpp"
#include "PendularLoop.hpp"
#include "PendularSync.hpp"

#include "FiniteStateGuard.hpp"
#include "PairSums.hpp"
#include "SimpleShearServo.hpp"

#include <core/Scene.hpp>
#include <pkg/common/Collider.hpp>
#include <pkg/common/ForceResetter.hpp>
#include <pkg/common/InsertionSortCollider.hpp>
#include <core/InteractionLoop.hpp>
#include <pkg/common/PeriodicEngines.hpp>

#include <algorithm>

namespace yade {

YADE_PLUGIN((SphereNewtonIntegrator));
CREATE_LOGGER(SphereNewtonIntegrator);

namespace {
	bool finite(const Vector3r& v) { return math::isfinite(v[0]) && math::isfinite(v[1]) && math::isfinite(v[2]); }

	// Whether the next step's prologue may flip the cell (Cell::flipCell, with flipFlippable):
	// a flip clears the collider's bounds, so that it runs whatever maxVelocitySq says. flipCell
	// keeps the coordinates of each base vector, in the frame of the other two and their normal,
	// within +-1/2; here they are taken now and one step of the velocity gradient on, and a
	// flip counts as near within one more step's change of +-1/2 (a spare write-back or two
	// around each flip, never a missed one).
	bool cellMayFlip(const Cell& cell, Real dt)
	{
		if (!cell.flipFlippable) return false;
		const Matrix3r now = cell.hSize, next = now + dt * cell.velGrad * now;
		for (int i = 0; i < 3; i++) {
			const int  j = (i + 1) % 3, k = (i + 2) % 3;
			const auto coordinates = [i, j, k](const Matrix3r& h) {
				Matrix3r base = h;
				base.col(i)   = h.col(j).cross(h.col(k));
				return Vector3r(base.inverse() * h.col(i));
			};
			const Vector3r a = coordinates(now), b = coordinates(next);
			for (const int m : { j, k })
				if (math::max(math::abs(a[m]), math::abs(b[m])) + math::abs(b[m] - a[m]) >= 0.5 - 1e-9) return true;
		}
		return false;
	}
}

bool SphereNewtonIntegrator::leanSettings() const
{
	return scene->isPeriodic && damping == 0 && !scene->trackEnergy && !densityScaling && mask <= 0 && !scene->bodies->useRedirection;
}

bool SphereNewtonIntegrator::takesLoopSums() const
{
	return leanSettings() && checkedEpoch == pendular::syncEpoch() && checkedCount == long(scene->bodies->size());
}

bool SphereNewtonIntegrator::syncEngine() const
{
	for (const auto& e : scene->engines)
		if (dynamic_cast<const PendularSync*>(e.get())) return true;
	return false;
}

bool SphereNewtonIntegrator::trustsSlots() const
{
	// Between two sync points only this integrator writes State, when every engine is one
	// of these and Python runs after the PendularSync (which makes its step a sync point).
	bool sync = false;
	for (const auto& p : scene->engines) {
		const Engine* e = p.get();
		if (dynamic_cast<const PendularSync*>(e)) sync = true;
		else if (dynamic_cast<const PeriodicEngine*>(e)) {
			if (!sync) return false;
		} else if (!(e == this || dynamic_cast<const ForceResetter*>(e) || dynamic_cast<const Collider*>(e) || dynamic_cast<const PendularLoop*>(e)
		             || dynamic_cast<const InteractionLoop*>(e) || dynamic_cast<const SimpleShearServo*>(e) || dynamic_cast<const FiniteStateGuard*>(e)))
			return false; // an engine that may write State
	}
	return sync;
}

bool SphereNewtonIntegrator::colliderMayRun(Real maxV) const
{
	// InsertionSortCollider::isActivated, one step ahead: a body out of its sweep (maxV 2), no
	// bounds (0), a container or sort flagged, bounds cleared by a flip of the cell; any other
	// collider runs every step.
	const auto* c = pendular::sortCollider(*scene);
	return !c || !(c->verletDist > 0 && c->numAction > 0) || maxV >= 1 || maxV == 0 || scene->interactions->dirty || scene->doSort
	        || (scene->isPeriodic && cellMayFlip(*scene->cell, scene->dt));
}

void SphereNewtonIntegrator::writeBack()
{
	if (!stateBehind) return;
	const long n = slots.size();
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static)
#endif
	for (long id = 0; id < n; id++) {
		const Slot& s = slots[id];
		if (!s.state) continue;
		State& st          = *s.state; // se3 itself: pos and ori are references into it
		st.se3.position    = s.pos;
		st.se3.orientation = s.ori;
		st.vel             = s.vel;
		st.angVel          = s.angVel;
	}
	stateBehind = false;
}

bool SphereNewtonIntegrator::kineticStress(Matrix3r& out) const
{
	if (!stateBehind) return false;
	// Only free standalone spheres take the lean path: no clump member to leave out.
	out = pairsums::kineticStressOf(scene, [this](auto&& add) {
		for (const Slot& s : slots)
			if (s.state) add(s.mass, s.pos, s.vel);
	});
	return true;
}

void SphereNewtonIntegrator::loadSlots(bool trusted, long runs)
{
	const auto& bodies = *scene->bodies;
	const long  n      = bodies.size();
	// The motion: only when something besides this integrator may have written State since its last lean step.
	const bool motion = !(trusted && slotsEpoch == pendular::syncEpoch() && slotsIter == scene->iter - 1 && long(slots.size()) == n);
	const bool bounds = motion || slotsColliderRuns != runs;
	if (!bounds) return;
	if (motion) slots.resize(n);
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static)
#endif
	for (long id = 0; id < n; id++) {
		const Body* b = bodies[id].get();
		Slot&       s = slots[id];
		if (motion) {
			s.state = b ? b->state.get() : nullptr;
			if (s.state) {
				const State& st = *s.state;
				s.pos = st.pos, s.vel = st.vel, s.angVel = st.angVel, s.ori = st.ori, s.mass = st.mass, s.inertia = st.inertia;
			}
		}
		s.bound = b && b->bound;
		if (s.bound) s.refPos = b->bound->refPos, s.sweepLength = b->bound->sweepLength;
	}
	slotsEpoch        = pendular::syncEpoch();
	slotsColliderRuns = runs;
}

bool SphereNewtonIntegrator::leanBodies()
{
	const auto& bodies = *scene->bodies;
	const long  n      = bodies.size();
	const bool  synced = syncEngine(); // a PendularSync counts the sync points: between two, the bodies did not change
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
		writeBack(); // NewtonIntegrator reads State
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
		writeBack();
		if (loop) loop->handOverPending(); // NewtonIntegrator reads the ForceContainer
		NewtonIntegrator::action();
		return;
	}
	const bool trusted = trustsSlots();
	const long runs    = pendular::colliderRuns(*scene);
	if (stateBehind && runs != slotsColliderRuns) ++staleColliderRuns; // it ran on State this integrator held back
	loadSlots(trusted, runs);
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
		Slot& s = slots[id];
		if (!s.state) continue;
		Vector3r f = forces.getForce(id), m = forces.getTorque(id);
		if (fromLoop) { // the pair forces, then what other engines put into the ForceContainer
			const Vector3r other = f, otherTorque = m;
			f = loop->pairForce(id);
			m = loop->pairTorque(id);
			if (other != Vector3r::Zero()) f += other;
			if (otherTorque != Vector3r::Zero()) m += otherTorque;
		}
		Vector3r linAccel = f / s.mass + gravity;
		if (homoDeform > 1) linAccel += prevVelGrad * s.vel; // the convective term
		s.vel += dt * linAccel;
		const Vector3r angAccel = m.cwiseQuotient(s.inertia);
		s.angVel += dt * angAccel;
		// leap-frog translation, with the change of the mean flow
		if (homoDeform) {
			const Vector3r dVel = dVelGrad * s.pos;
			s.vel += dVel;
		}
		s.pos += s.vel * dt;
		// leap-frog rotation of a sphere, with the change of the mean spin
		if (homoDeform) s.angVel += dSpin;
		const Real angle2 = s.angVel.squaredNorm();
		if (angle2 != 0) {
			const Real        angle = sqrt(angle2);
			const Quaternionr q(AngleAxisr(angle * dt, s.angVel / angle));
			s.ori = q * s.ori;
		}
		s.ori.normalize();
		// what the collider reads: 2 when the body left its bound's sweep, else 0.5
		if (s.bound) {
			const Vector3r disp    = s.pos - s.refPos;
			const Real     maxDisp = math::max(math::abs(disp[0]), math::max(math::abs(disp[1]), math::abs(disp[2])));
			maxV                   = math::max(maxV, (!maxDisp || maxDisp < s.sweepLength) ? Real(0.5) : Real(2));
		}
		if (!(finite(s.pos) && finite(s.vel) && finite(s.angVel))) firstBad = std::min(firstBad, id);
		if (!trusted) { // State written through (se3 itself: pos and ori are references into it)
			State& st          = *s.state;
			st.se3.position    = s.pos;
			st.se3.orientation = s.ori;
			st.vel             = s.vel;
			st.angVel          = s.angVel;
		}
		if (next) {
			next[id].position        = s.pos;
			next[id].velocity        = s.vel;
			next[id].angularVelocity = s.angVel;
		}
	}
	slotsIter   = scene->iter;
	stateBehind = trusted;
	if (trusted && (firstBad < n || colliderMayRun(maxV))) writeBack(); // the collider (or the guard's message) reads State
	if (next) loop->bodiesFilled();
	maxVelocitySq = maxV;
	prevCellSize  = cell.getSize();
	prevVelGrad = cell.prevVelGrad = cell.velGrad;
	finiteCheckedIter              = scene->iter;
	firstNonFinite                 = firstBad < n ? firstBad : -1;
	++leanSteps;
}

} // namespace yade
