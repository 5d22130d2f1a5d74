#include "PendularLoop.hpp"
#include "PairLanes.hpp"
#include "PairSums.hpp"
#include "PendularSync.hpp"
#include "SimpleShearServo.hpp"
#include "SphereNewtonIntegrator.hpp"

#include <core/Scene.hpp>
#include <pkg/common/Sphere.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#ifdef YADE_OPENMP
#include <omp.h>
#endif

namespace yade {

YADE_PLUGIN((PendularLoop));

using pendular::BodySlot;

namespace {
	// Where a pair's second body is seen from the first across the periodic boundary: the
	// shift of its image's position and velocity. Most pairs lie within the cell: zero, without
	// the matrix products.
	struct CellImage {
		const Cell* cell; // null: not periodic
		Matrix3r    hSize;
		explicit CellImage(const Scene& scene)
		        : cell(scene.isPeriodic ? scene.cell.get() : nullptr)
		        , hSize(cell ? cell->hSize : Matrix3r::Zero())
		{
		}
		// Inline: called once or more per pair (out of line, 3 % of a dry step in calls).
		__attribute__((always_inline)) bool across(const pendular::TableEntry& e) const { return cell && e.cellDist != Vector3i::Zero(); }
		__attribute__((always_inline)) Vector3r shift(const pendular::TableEntry& e) const { return across(e) ? Vector3r(hSize * e.cellDist.cast<Real>()) : Vector3r::Zero(); }
		__attribute__((always_inline)) Vector3r shiftVel(const pendular::TableEntry& e) const { return across(e) ? cell->intrShiftVel(e.cellDist) : Vector3r::Zero(); }
	};

	// How far the reach (the largest distance a body has moved since reachFrom) may grow before a
	// potential pair found ``gap`` apart at reach ``then`` can close: its gap shrinks by at most
	// the two bodies' displacements since, each no more than the reach now plus then. Less 1e-9 of
	// the detection distance, far above the rounding of the distances.
	inline Real clearance(Real gap, Real detectionDistance, Real then) { return 0.5 * (gap - 1e-9 * detectionDistance) - then; }
	// A positive clearance as a float no larger (rounding to nearest moves it by 2^-24 of itself at most).
	inline float downToFloat(Real c) { return float(c * (1 - 0x1p-23)); }
}

void PendularLoop::gatherBodies()
{
	const auto& all    = *scene->bodies;
	const auto  sphere = Sphere::getClassIndexStatic();
	const long  n      = all.size();
	bodies.resize(n);
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static)
#endif
	for (long id = 0; id < n; id++) {
		const Body* b = all[id].get();
		BodySlot&   s = bodies[id];
		s.kind        = !b ? BodySlot::missing : !b->shape ? BodySlot::shapeless : b->shape->getClassIndex() != sphere ? BodySlot::other : BodySlot::sphere;
		if (s.kind != BodySlot::sphere) continue;
		const State& st   = *b->state;
		s.position        = st.se3.position;
		s.velocity        = st.vel;
		s.angularVelocity = st.angVel;
		s.radius          = static_cast<const Sphere*>(b->shape.get())->radius;
	}
}

pendular::BodySlot* PendularLoop::bodiesToFill(size_t n)
{
	// Only with a PendularSync to say when Python may have moved bodies, and the same bodies.
	if (!syncEngine || bodies.size() != n || builtScene != scene) return nullptr;
	if (refreshNext || nextBodies.size() != n) { // kinds and radii as gathered; the integrator writes the motion
		nextBodies  = bodies;
		refreshNext = false;
	}
	return nextBodies.data();
}

Real PendularLoop::reach()
{
	// Only where a PendularSync marks the sync points, after which Python may have changed radii,
	// bodies or the detection factor: without one, every potential pair is checked every step.
	if (!syncEngine) return std::numeric_limits<Real>::infinity();
	const long n = bodies.size();
	if (reachRebuilds != rebuilds || reachEpoch != pendular::syncEpoch() || long(reachFrom.size()) != n) {
		reachFrom.resize(n);
		for (long id = 0; id < n; id++)
			reachFrom[id] = bodies[id].position;
		for (auto& e : entries)
			e.clear = -1;
		reachRebuilds = rebuilds, reachEpoch = pendular::syncEpoch();
		return 0;
	}
	Real farthest = 0;
	for (long id = 0; id < n; id++)
		if (bodies[id].kind == BodySlot::sphere) farthest = math::max(farthest, (bodies[id].position - reachFrom[id]).squaredNorm());
	return math::sqrt(farthest);
}

void PendularLoop::prepareSums(size_t n)
{
#ifdef YADE_OPENMP
	const size_t threads = omp_get_max_threads();
#else
	const size_t threads = 1;
#endif
	if (sums.size() == threads && sums[0].force.size() == n) return; // each thread zeroes its own in the pass
	sums.assign(threads, ThreadSums());
	for (auto& t : sums) {
		t.force.assign(n, Vector3r::Zero());
		t.torque.assign(n, Vector3r::Zero());
	}
}

void PendularLoop::zeroSums(ThreadSums& mine)
{
	std::fill(mine.force.begin(), mine.force.end(), Vector3r::Zero());
	std::fill(mine.torque.begin(), mine.torque.end(), Vector3r::Zero());
	mine.servo = ServoPairSums();
}

void PendularLoop::handOverSums()
{
	const size_t n = bodies.size();
	for (size_t id = 0; id < n; id++) {
		const Vector3r f = pairForce(id), t = pairTorque(id);
		if (f == Vector3r::Zero() && t == Vector3r::Zero()) continue;
		scene->forces.addForce(id, f);
		scene->forces.addTorque(id, t);
	}
	// Folded in now: ForceResetter clears only the summed forces, sync() the threads' buffers.
	scene->forces.sync();
	forcesPending = false;
}

void PendularLoop::handOverPending()
{
	if (forcesPending) handOverSums();
}

bool PendularLoop::tableCurrent() const
{
	return builtScene == scene && !reloadRequested && builtEdits == pendular::pairEdits() && builtColliderRuns == pendular::colliderRuns(*scene)
	        && builtPairs == scene->interactions->size() && builtBodies == scene->bodies->size() && wetTable == physFunctor->isWet();
}

SimpleShearServo* PendularLoop::servoToFeed() const
{
	for (const auto& e : scene->engines)
		if (auto* s = dynamic_cast<SimpleShearServo*>(e.get())) return s;
	return nullptr;
}

bool PendularLoop::lanesAvailable() const { return pendular::lanes::available(); }

long PendularLoop::bytesPerPair() const
{
	const size_t state = wetTable ? sizeof(pendular::WetPairState) : sizeof(pendular::DryPairState);
	const size_t real  = wetTable ? wetStates.size() : dryStates.size();
	const size_t cls   = wetTable ? wetClasses.all.size() * sizeof(pendular::WetPairClass) : dryClasses.all.size() * sizeof(pendular::DryPairClass);
	return entries.empty() ? 0 : long((entries.size() * sizeof(pendular::TableEntry) + real * state + cls) / entries.size());
}

void PendularLoop::rebuild()
{
	const bool wet   = physFunctor->isWet();
	const bool carry = builtScene == scene && !reloadRequested && builtEdits == pendular::pairEdits() && wet == wetTable;
	wetTable         = wet;
	if (wet) {
		rebuildWith(wetStates, wetClasses, carry);
		dryStates.clear();
		dryClasses.all.clear();
	} else {
		rebuildWith(dryStates, dryClasses, carry);
		wetStates.clear();
		wetClasses.all.clear();
	}
	builtScene        = scene;
	builtEdits        = pendular::pairEdits();
	builtColliderRuns = pendular::colliderRuns(*scene);
	builtPairs        = scene->interactions->size();
	builtBodies       = scene->bodies->size();
	reloadRequested   = false;
	++rebuilds;
}

template <class S, class C> void PendularLoop::rebuildWith(std::vector<S>& states, pendular::PairClasses<C>& classes, bool carry)
{
	auto&       intrs    = *scene->interactions;
	const long  n        = intrs.size();
	const auto  capIndex = CapillaryHertzPhys::getClassIndexStatic();
	const auto  scIndex  = ScGeom::getClassIndexStatic();
	if (!carry) classes.all.clear(); // states read from the objects again: their classes too
	std::vector<S>                  fresh;
	std::vector<const Interaction*> freshOwners;
	fresh.reserve(n); // room for every pair: slots are taken in the parallel loop without moving the others
	freshOwners.reserve(n);
	entries.resize(n);
	for (long j = 0; j < n; j++) {
		Interaction*          I = intrs[j].get();
		pendular::TableEntry& e = entries[j];
		e                       = pendular::TableEntry { I, I->getId1(), I->getId2(), I->cellDist };
		if (!I->isReal()) continue;
		if (I->phys->getClassIndex() != capIndex || I->geom->getClassIndex() != scIndex)
			throw std::invalid_argument("PendularLoop: pair " + std::to_string(e.id1) + "-" + std::to_string(e.id2) + " has "
			                            + I->geom->getClassName() + " and " + I->phys->getClassName()
			                            + ", not ScGeom and CapillaryHertzPhys (use the generic InteractionLoop)");
		auto*     p    = static_cast<CapillaryHertzPhys*>(I->phys.get());
		const int slot = p->tableSlot;
		if (carry && slot >= 0 && size_t(slot) < states.size() && owners[slot] == I) fresh.push_back(states[slot]);
		else {
			fresh.emplace_back();
			pendular::adopt(fresh.back(), *p, *static_cast<const ScGeom*>(I->geom.get()), classes);
		}
		freshOwners.push_back(I);
		e.slot = p->tableSlot = int(fresh.size()) - 1;
		e.real                = true;
	}
	states.swap(fresh);
	owners.swap(freshOwners);
}

void PendularLoop::action()
{
	if (!geomFunctor || !physFunctor || !lawFunctor) throw std::invalid_argument("PendularLoop needs geomFunctor, physFunctor and lawFunctor");
	geomFunctor->scene = physFunctor->scene = lawFunctor->scene = scene;
#ifdef YADE_OPENMP
	// OpenMP keeps the thread count per calling thread, and YADE starts a new one for each run.
	if (threads > 0 && omp_get_max_threads() != threads) omp_set_num_threads(threads);
#endif
	syncEngine = false;
	consumer   = nullptr;
	for (const auto& e : scene->engines) {
		syncEngine = syncEngine || dynamic_cast<const PendularSync*>(e.get());
		if (!consumer) consumer = dynamic_cast<SphereNewtonIntegrator*>(e.get());
	}
	if (!tableCurrent()) rebuild();
	if (wetTable) step(wetStates, wetClasses);
	else
		step(dryStates, dryClasses);
	// Without a PendularSync to say when, the objects are brought up to date every step.
	if (!syncEngine) sync();
}

template <class S, class C> void PendularLoop::step(std::vector<S>& states, pendular::PairClasses<C>& classes)
{
	Ig2_Sphere_Sphere_ScGeom&                 geom = *geomFunctor;
	Ip2_FrictMat_FrictMat_CapillaryHertzPhys& phys = *physFunctor;
	Law2_ScGeom_CapillaryHertzPhys_Pendular&  law  = *lawFunctor;
	const CellImage image(*scene);
	auto&           intrs     = *scene->interactions;
	const Real      detection = geom.interactionDetectionFactor, dt = scene->dt;
	const bool      ratchet   = geom.avoidGranularRatcheting;
	const SimpleShearServo* servo = servoToFeed();
	// The servo's sums on the steps it updates in (and every step with energy tracking: its cell work).
	const bool wantServo = servo && (scene->iter - servo->lastUpdate >= servo->interval || scene->trackEnergy);
	if (nextBodiesIter == scene->iter && nextBodiesEpoch == pendular::syncEpoch() && nextBodies.size() == scene->bodies->size())
		bodies.swap(nextBodies);
	else {
		gatherBodies();
		refreshNext = true;
	}
	nextBodiesIter = -1;
	prepareSums(bodies.size());
	std::string badBody;
	const long  known = bodies.size();
	const long  n     = entries.size();
	int         team  = 1;
	// Four persisting contacts at a time where the CPU has AVX2 (PairLanes.hpp); the rest one at a time.
	const bool useLanes = lanes && pendular::lanes::available() && ratchet && !scene->trackEnergy;
	const Real reachNow = reach();
	long       inLanes  = 0, skipped = 0;
#ifdef YADE_OPENMP
#pragma omp parallel
#endif
	{
#ifdef YADE_OPENMP
		ThreadSums& mine = sums[omp_get_thread_num()];
#pragma omp master
		team = omp_get_num_threads();
#else
		ThreadSums& mine = sums[0];
#endif
		zeroSums(mine);
#ifdef YADE_OPENMP
#pragma omp barrier
#endif
		// Each thread's servo sums on its own stack, stored once (the threads' sums lie side by side).
		ServoPairSums servo;
		// The pairs in chunks of 256 (a thread's share, as schedule(dynamic, 256) gave them):
		// first a chunk's persisting contacts four at a time, then every pair in table order,
		// so that the force sums keep the one-pair route's order.
		constexpr long                                     chunk = 256;
		Law2_ScGeom_CapillaryHertzPhys_Pendular::PairForces forces[chunk]; // the chunk's, from the lanes or one pair
		bool                                               fromLanes[chunk];
		long                                               mineInLanes = 0, mineSkipped = 0;
		// Inline: out of line, a lambda of a template is called through the PLT, once per pair.
		const auto onePair = [&](long i, Law2_ScGeom_CapillaryHertzPhys_Pendular::PairForces& out) __attribute__((always_inline)) -> bool {
			pendular::TableEntry& e   = entries[i];
			const Body::id_t      id1 = e.id1, id2 = e.id2;
			if (id1 < 0 || id2 < 0 || id1 >= known || id2 >= known || bodies[id1].kind == BodySlot::missing || bodies[id2].kind == BodySlot::missing) {
				scene->interactions->requestErase(e.I);
				e.real = false;
				return false;
			}
			const BodySlot &s1 = bodies[id1], &s2 = bodies[id2];
			if (s1.kind == BodySlot::shapeless || s2.kind == BodySlot::shapeless) return false;
			if (s1.kind == BodySlot::other || s2.kind == BodySlot::other) {
				const auto& b = Body::byId(s1.kind == BodySlot::other ? id1 : id2, scene);
#ifdef YADE_OPENMP
#pragma omp critical(pendularLoopBadBody)
#endif
				badBody = "PendularLoop handles spheres only: body " + std::to_string(b->id) + " is a " + b->shape->getClassName()
				        + " (use the generic InteractionLoop)";
				return false;
			}
			const Vector3r shift2 = image.shift(e);
			if (!e.real) {
				// The geometry functor's own test for a potential pair, in its arithmetic.
				const Real detectionDistance = detection * (s1.radius + s2.radius), distanceSq = ((s2.position + shift2) - s1.position).squaredNorm();
				if (math::pow(detectionDistance, 2) - distanceSq < 0) {
					// Within the cell: skipped until the bodies can have closed the gap (an image's shift moves with the cell).
					// A clearance found earlier stays valid: it is written only where the pair may be skipped next step.
					if (!image.across(e)) {
						const Real c = clearance(math::sqrt(distanceSq) - detectionDistance, detectionDistance, reachNow);
						if (c > reachNow) e.clear = downToFloat(c);
					}
					return false;
				}
				// A new real pair: made by the functors on YADE's objects, as the generic loop makes it.
				const shared_ptr<Interaction>& I  = intrs[i];
				const shared_ptr<Body>&        b1 = Body::byId(id1, scene);
				const shared_ptr<Body>&        b2 = Body::byId(id2, scene);
				if (consumer) {
#ifdef YADE_OPENMP
#pragma omp critical(pendularStateWrite)
#endif
					consumer->writeBackBody(id1), consumer->writeBackBody(id2); // the functors read State
				}
				if (!geom.Ig2_Sphere_Sphere_ScGeom::go(b1->shape, b2->shape, *b1->state, *b2->state, shift2, /*force*/ false, I)) return false;
				phys.Ip2_FrictMat_FrictMat_CapillaryHertzPhys::go(b1->material, b2->material, I);
				I->iterMadeReal = scene->iter;
				auto* g = static_cast<ScGeom*>(I->geom.get());
				auto* p = static_cast<CapillaryHertzPhys*>(I->phys.get());
				if (!law.pairForces(g, p, I.get(), out)) {
					scene->interactions->requestErase(I);
					return false;
				}
#ifdef YADE_OPENMP
#pragma omp critical(pendularTableSlot)
#endif
				{
					if (e.slot < 0) {
						e.slot = int(states.size());
						states.emplace_back();
						owners.push_back(nullptr);
					}
					pendular::adopt(states[e.slot], *p, *g, classes); // its class looked up (or added) under the lock
					owners[e.slot] = I.get();
				}
				p->tableSlot = e.slot;
				e.real       = true;
			} else {
				S&             s        = states[e.slot];
				const bool     across   = image.across(e);
				const Vector3r shiftVel = image.shiftVel(e);
				// A pair apart this step (a distant bridge, a contact just parted) needs its normal
				// and gap only: the law reads the rest for a touching pair.
				auto g = pendular::separation(s1, s2, shift2);
				if (g.penetrationDepth >= 0) {
					pendular::addContactGeometry(g, s1, s2, shift2, shiftVel, dt, ratchet);
					pendular::addFrameRotation(g, s.normal, s1, s2, dt);
				}
				s.normal                = g.normal;
				const auto     relative = [&]() {
					Vector3r v = s2.velocity - s1.velocity;
					if (across) v += shiftVel;
					return v;
				};
				if (!law.pairLaw(g, s, id1, id2, relative, out)) {
					scene->interactions->requestErase(e.I);
					e.real = false;
					return false;
				}
			}
			return true;
		};
#ifdef YADE_OPENMP
#pragma omp for schedule(dynamic, 1) nowait
#endif
		for (long i0 = 0; i0 < n; i0 += chunk) {
			const long i1 = std::min(n, i0 + chunk);
			std::fill(fromLanes, fromLanes + (i1 - i0), false);
			if (useLanes) {
				pendular::lanes::Contact<S> group[4];
				long                        at[4];
				int                         filled = 0;
				for (long i = i0; i < i1; i++) {
					const pendular::TableEntry& e = entries[i];
					if (!e.real || e.id1 < 0 || e.id2 < 0 || e.id1 >= known || e.id2 >= known) continue;
					const BodySlot &s1 = bodies[e.id1], &s2 = bodies[e.id2];
					if (s1.kind != BodySlot::sphere || s2.kind != BodySlot::sphere) continue;
					S& st = states[e.slot];
					if (!st.isContact) continue;
					if constexpr (pendular::HasBridge<S>::value)
						if (pendular::constantsOf(st).wet && !st.bridge) continue; // a bridge to make: one at a time
					group[filled] = { &st, &s1, &s2, image.shift(e), image.shiftVel(e), image.across(e), &forces[i - i0] };
					at[filled++]  = i - i0;
					if (filled < 4) continue;
					const int missed = pendular::lanes::run(group, dt);
					for (int j = 0; j < 4; j++)
						if (!(missed >> j & 1)) fromLanes[at[j]] = true, ++mineInLanes;
					filled = 0;
				}
			}
			for (long i = i0; i < i1; i++) {
				auto& out = forces[i - i0];
				if (!fromLanes[i - i0]) {
					if (!entries[i].real && reachNow < entries[i].clear) { // apart by more than the bodies have moved
						++mineSkipped;
						continue;
					}
					if (!onePair(i, out)) continue;
				}
				const pendular::TableEntry& e   = entries[i];
				const Body::id_t            id1 = e.id1, id2 = e.id2;
				mine.force[id1] += out.force;
				mine.force[id2] -= out.force;
				if (out.torques) {
					mine.torque[id1] += out.torque1;
					mine.torque[id2] += out.torque2;
				}
				if (wantServo) {
					// As SimpleShearServo's own sums (pairsums::reduceRealPairs): branch x2 - x1 across the boundary.
					const S&       s      = states[e.slot];
					const auto&    c      = pendular::constantsOf(s);
					const Vector3r branch = (bodies[id2].position - bodies[id1].position) + image.shift(e);
					pairsums::addServoTerm(servo, pendular::normalForce(s) + s.shearForce, branch, s.kn,
					                       pendular::dampingCoefficient(c.dampingRatio, c.reducedMass, s.kn));
				}
			}
		}
		mine.servo = servo;
#ifdef YADE_OPENMP
#pragma omp atomic
#endif
		inLanes += mineInLanes;
#ifdef YADE_OPENMP
#pragma omp atomic
#endif
		skipped += mineSkipped;
	}
	laneContacts  = inLanes;
	skippedChecks = skipped;
	for (size_t k = team; k < sums.size(); k++) // a smaller team than OpenMP's maximum: the rest of the sums too
		zeroSums(sums[k]);
	if (!badBody.empty()) throw std::invalid_argument(badBody);
	// SphereNewtonIntegrator takes the forces from the table's sums (they reach O.forces at the
	// next sync point); any other integrator, from the ForceContainer.
	forcesPending = true;
	if (!consumer || !consumer->takesLoopSums()) handOverSums();
	if (wantServo) {
		ServoPairSums total;
		for (const auto& t : sums) {
			total.contact += t.servo.contact;
			total.k += t.servo.k;
			total.c += t.servo.c;
		}
		total.iter = scene->iter;
		servoSums  = total;
	}
	steppedIter = scene->iter;
}

template <class S> void PendularLoop::writeBackAll(const std::vector<S>& states)
{
	// The step's geometry again, from the bodies as the step gathered them: the objects get
	// what the generic loop would have left in them.
	const CellImage image(*scene);
	const Real      dt      = scene->dt;
	const bool      ratchet = geomFunctor->avoidGranularRatcheting;
	const long      n       = entries.size();
#ifdef YADE_OPENMP
#pragma omp parallel for schedule(static)
#endif
	for (long i = 0; i < n; i++) {
		const pendular::TableEntry& e = entries[i];
		if (!e.real) continue;
		const auto g = pendular::currentGeometry(bodies[e.id1], bodies[e.id2], image.shift(e), image.shiftVel(e), dt, ratchet);
		pendular::writeBack(states[e.slot], g, *static_cast<ScGeom*>(e.I->geom.get()), *static_cast<CapillaryHertzPhys*>(e.I->phys.get()));
	}
}

boost::python::object PendularLoop::tableState(Body::id_t id1, Body::id_t id2) const
{
	for (const auto& e : entries) {
		if (!e.real || e.id1 != id1 || e.id2 != id2) continue;
		boost::python::dict d;
		const auto          fill = [&d](const auto& s) {
                        d["normal"]       = s.normal;
                        d["shearForce"]   = s.shearForce;
                        d["normalForce"]  = pendular::normalForce(s);
                        d["fElastic"]     = s.fElastic;
                        d["fViscous"]     = s.fViscous;
                        d["fCap"]         = pendular::capillaryForce(s);
                        d["isContact"]    = s.isContact;
                        d["contactStart"] = s.contactStart;
                        if constexpr (pendular::HasBridge<std::decay_t<decltype(s)>>::value) {
                                d["bridge"]      = s.bridge;
                                d["bridgeStart"] = s.bridgeStart;
                        }
		};
		if (wetTable) fill(wetStates[e.slot]);
		else
			fill(dryStates[e.slot]);
		return d;
	}
	return boost::python::object();
}

void PendularLoop::sync()
{
	if (scene)
		for (const auto& e : scene->engines)
			if (auto* newton = dynamic_cast<SphereNewtonIntegrator*>(e.get())) newton->writeBack(); // the bodies too
	if (steppedIter < 0 || syncedIter == steppedIter) return; // nothing stepped since the objects were last written
	handOverPending(); // O.forces, for Python
	if (!scene || builtPairs != scene->interactions->size())
		throw std::runtime_error("PendularLoop.sync: the interaction container changed since the last step; step once more first");
	if (wetTable) writeBackAll(wetStates);
	else
		writeBackAll(dryStates);
	syncedIter = steppedIter;
	++syncs;
}

} // namespace yade
