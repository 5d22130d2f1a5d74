// The law of one pair, written once for both routes: YADE's objects (ScGeom and
// CapillaryHertzPhys, the generic InteractionLoop) and PendularLoop's pair table (flat
// arrays). Both instantiate the same templates, so they do the same arithmetic in the same
// order: on one thread the two routes give the same numbers, bit for bit.
#pragma once

#include "HertzMindlinForces.hpp"
#include "PendularCapillary.hpp"

#include <core/Scene.hpp>

#include <type_traits>

namespace yade {
namespace pendular {

	// Whether a pair state carries a liquid bridge (a dry table's states do not).
	template <class P> struct HasBridge : std::true_type { };

	template <class P> inline BridgeCoefs coefsOf(const P& p) { return p.coefs(); }

	// A bridge's potential at gap h: the model's integral of its force from h to D0; in
	// overlap the force keeps its contact value, so the potential goes on linearly.
	template <class P> Real bridgePotential(const BridgeModel& model, Real h, const P& p)
	{
		const auto c = coefsOf(p);
		return h >= 0 ? model.potential(math::min(h, p.D0), p.D0, c) : model.potential(0, p.D0, c) - model.force(0, c) * h;
	}

} // namespace pendular

// ``geom`` offers penetrationDepth, normal, radius1, radius2, rotate(ft) and shearIncrement()
// (ScGeom, or the table's per-step geometry); ``p`` the fields of CapillaryHertzPhys the law
// uses; ``relativeVelocity()`` returns v2 - v1 across the periodic boundary (called only
// for a damped contact).
template <class G, class P, class V>
bool Law2_ScGeom_CapillaryHertzPhys_Pendular::pairLaw(const G& geom, P& p, Body::id_t id1, Body::id_t id2, V&& relativeVelocity,
                                                      PairForces& out)
{
	const Real     pen      = geom.penetrationDepth; // = -h
	const bool     touching = pen >= 0;
	const Vector3r n        = geom.normal;
	const bool     energy   = scene->trackEnergy;
	Real           lost     = 0; // elastic energy the tangential spring lost without work (energy tracking)

	if (touching) {
		if (!p.isContact) {
			p.isContact        = true;
			p.contactStart     = scene->time;
			p.contactStartIter = scene->iter;
			p.ks               = 0;
			p.shearForce       = Vector3r::Zero();
		}
		p.fElastic       = pendular::hertzForce(p.kno, pen);
		p.kn             = pendular::hertzStiffness(p.kno, pen);
		const Real ksNew = p.kso * math::sqrt(pen);
		Vector3r&  ft    = geom.rotate(p.shearForce);
		if (energy) lost = pendular::stiffnessChangeLoss(ft, p.ks, ksNew);
		const auto u     = pendular::updateTangentialForce(ft, p.ks, ksNew, geom.shearIncrement(), p.tangensOfFrictionAngle * p.fElastic);
		p.isSliding      = u.sliding;
		p.ks             = ksNew;
		Real vApproach   = 0;
		if (p.dampingRatio > 0) {
			const Vector3r v = relativeVelocity();
			vApproach        = -n.dot(v);
			p.fViscous       = math::max(pendular::viscousForce(p.dampingRatio, p.reducedMass, p.kn, vApproach), -p.fElastic);
		}
		if (energy) {
			scene->energy->add(u.slipLoss, "plastDissip", plastDissipIx, /*reset*/ false);
			scene->energy->add(p.fViscous * vApproach * scene->dt, "viscDissip", viscDissipIx, false);
			scene->energy->add(pendular::hertzEnergy(p.kno, pen) + pendular::tangentialEnergy(p.shearForce, p.ks), "elastPotential",
			                   elastPotentialIx, /*reset*/ true);
		}
	} else if (p.isContact) {
		recordEnding(id1, id2, 0, p.contactStart, p.contactStartIter);
		lost        = pendular::tangentialEnergy(p.shearForce, p.ks); // released at separation
		p.isContact = p.isSliding = false;
		p.fElastic = p.fViscous = p.kn = p.ks = 0;
		p.contactStart                        = NaN;
		p.contactStartIter                    = -1;
		p.shearForce                          = Vector3r::Zero();
	}
	if (energy && lost != 0) scene->energy->add(lost, "tangStiffDissip", tangStiffDissipIx, false);

	bool bridged = false;
	Real fCap    = 0;
	if constexpr (pendular::HasBridge<P>::value) {
		if (p.wet) {
			const Real  h     = -pen;
			const auto& model = pendular::bridgeModels()[p.forceModel];
			if (!p.bridge) {
				if (touching || (!p.hysteresis && h <= p.D0)) {
					p.bridge          = true;
					p.bridgeStart     = scene->time;
					p.bridgeStartIter = scene->iter;
					// The bridge appears with its (negative) potential: surface energy released.
					if (energy) scene->energy->add(-pendular::bridgePotential(model, h, p), "capFormation", capFormationIx, false);
				}
			} else if (h > p.D0) {
				recordEnding(id1, id2, 1, p.bridgeStart, p.bridgeStartIter);
				p.bridge = false;
			}
			p.fCap = p.bridge ? model.force(math::max(h, Real(0)), pendular::coefsOf(p)) : 0;
			if (energy && p.bridge) scene->energy->add(pendular::bridgePotential(model, h, p), "capPotential", capPotentialIx, true);
		}
		bridged = p.bridge;
		fCap    = p.fCap;
	}
	if (!touching && !bridged) return false;

	p.normalForce = (p.fElastic + p.fViscous + fCap) * n;
	// Force on body 1; torque arms to the contact point, normal parts give none.
	out.force   = -p.normalForce - p.shearForce;
	out.torques = touching;
	if (touching) {
		out.torque1 = (geom.radius1 - 0.5 * pen) * n.cross(out.force);
		out.torque2 = (geom.radius2 - 0.5 * pen) * n.cross(out.force);
	}
	return true;
}

} // namespace yade
