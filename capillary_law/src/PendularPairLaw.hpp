// The law of one pair, written once for both routes: YADE's objects (ScGeom and
// CapillaryHertzPhys, the generic InteractionLoop) and PendularLoop's pair table (flat
// arrays). Both instantiate the same templates, so they do the same arithmetic in the same
// order: on one thread the two routes give the same numbers, bit for bit.
#pragma once

#include "HertzMindlinForces.hpp"
#include "PairTable.hpp"
#include "PendularCapillary.hpp"

#include <core/Scene.hpp>

namespace yade {
namespace pendular {

	// A bridge's potential at gap h: the model's integral of its force from h to D0; in
	// overlap the force keeps its contact value, so the potential goes on linearly.
	template <class C> Real bridgePotential(const BridgeModel& model, Real h, const C& constants)
	{
		const auto c  = constants.coefs();
		const Real D0 = constants.D0;
		return h >= 0 ? model.potential(math::min(h, D0), D0, c) : model.potential(0, D0, c) - model.force(0, c) * h;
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
	const auto&    c        = pendular::constantsOf(p);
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
		p.fElastic       = pendular::hertzForce(c.kno, pen);
		p.kn             = pendular::hertzStiffness(c.kno, pen);
		const Real ksNew = c.kso * math::sqrt(pen);
		Vector3r&  ft    = geom.rotate(p.shearForce);
		if (energy) lost = pendular::stiffnessChangeLoss(ft, p.ks, ksNew);
		const auto u     = pendular::updateTangentialForce(ft, p.ks, ksNew, geom.shearIncrement(), c.tangensOfFrictionAngle * p.fElastic);
		p.isSliding      = u.sliding;
		p.ks             = ksNew;
		Real vApproach   = 0;
		if (c.dampingRatio > 0) {
			const Vector3r v = relativeVelocity();
			vApproach        = -n.dot(v);
			p.fViscous       = math::max(pendular::viscousForce(c.dampingRatio, c.reducedMass, p.kn, vApproach), -p.fElastic);
		}
		if (energy) {
			scene->energy->add(u.slipLoss, "plastDissip", plastDissipIx, /*reset*/ false);
			scene->energy->add(p.fViscous * vApproach * scene->dt, "viscDissip", viscDissipIx, false);
			scene->energy->add(pendular::hertzEnergy(c.kno, pen) + pendular::tangentialEnergy(p.shearForce, p.ks), "elastPotential",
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
		if (c.wet) {
			const Real  h     = -pen;
			const auto  model = [&c]() -> const pendular::BridgeModel& { return pendular::bridgeModels()[c.forceModel]; }; // energy only
			if (!p.bridge) {
				if (touching || (!c.hysteresis && h <= c.D0)) {
					p.bridge          = true;
					p.bridgeStart     = scene->time;
					p.bridgeStartIter = scene->iter;
					// The bridge appears with its (negative) potential: surface energy released.
					if (energy) scene->energy->add(-pendular::bridgePotential(model(), h, c), "capFormation", capFormationIx, false);
				}
			} else if (h > c.D0) {
				recordEnding(id1, id2, 1, p.bridgeStart, p.bridgeStartIter);
				p.bridge = false;
			}
			p.fCap = p.bridge ? pendular::bridgeForce(c.forceModel, math::max(h, Real(0)), c.coefs()) : 0;
			if (energy && p.bridge) scene->energy->add(pendular::bridgePotential(model(), h, c), "capPotential", capPotentialIx, true);
		}
		bridged = p.bridge;
		fCap    = p.fCap;
	}
	if (!touching && !bridged) return false;

	const Vector3r normalForce = (p.fElastic + p.fViscous + fCap) * n;
	pendular::setNormalForce(p, normalForce);
	// Force on body 1; torque arms to the contact point, normal parts give none.
	out.force   = -normalForce - p.shearForce;
	out.torques = touching;
	if (touching) {
		out.torque1 = (geom.radius1 - 0.5 * pen) * n.cross(out.force);
		out.torque2 = (geom.radius2 - 0.5 * pen) * n.cross(out.force);
	}
	return true;
}

} // namespace yade
