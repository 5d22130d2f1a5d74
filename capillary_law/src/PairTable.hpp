// PendularLoop's pair table: every pair of the interaction container in flat arrays, the
// real pairs' state beside them, and the per-step geometry computed from gathered body
// state. What lives here is the state of the pairs between two sync points; YADE's
// ScGeom and CapillaryHertzPhys objects get it back at each (PendularLoop::sync).
#pragma once

#include "PendularPairLaw.hpp"

#include <core/Interaction.hpp>
#include <pkg/dem/ScGeom.hpp>

#include <vector>

namespace yade {
namespace pendular {

	// One pair of the container, in the container's order: what the distance check of a
	// potential pair reads, and where a real pair's state is.
	struct TableEntry {
		Interaction* I;
		Body::id_t   id1, id2;
		Vector3i     cellDist;
		int          slot = -1;    // its state's index, kept when the pair ends (-1: never real in this table)
		bool         real = false; // a real pair (its state at ``slot``), else a potential one
	};

	// A body as the loop reads it, gathered once per step.
	struct BodySlot {
		enum Kind : char { sphere, missing, shapeless, other } kind = missing;
		Vector3r position, velocity, angularVelocity;
		Real     radius = 0;
	};

	// The geometry of a real pair this step, in the arithmetic of Ig2_Sphere_Sphere_ScGeom::go
	// and ScGeom::precompute (the fields the law reads, under ScGeom's names).
	struct PairGeometry {
		Real     penetrationDepth, radius1, radius2;
		Vector3r normal, contactPoint, shearInc, orthonormalAxis, twistAxis;

		Vector3r& rotate(Vector3r& ft) const
		{
			ft -= ft.cross(orthonormalAxis);
			ft -= ft.cross(twistAxis);
			return ft;
		}
		const Vector3r& shearIncrement() const { return shearInc; }
	};

	// The state of a dry pair: its constants, its contact state, and its last geometry.
	struct DryPairState {
		const Interaction* owner = nullptr; // the interaction this slot belongs to (nullptr: free)
		Real               kno, kso, tangensOfFrictionAngle, dampingRatio, reducedMass;
		Vector3r           shearForce, normalForce, normal, contactPoint, shearInc;
		Real               penetrationDepth, ks, kn, fElastic, fViscous, contactStart;
		long               contactStartIter;
		bool               isContact, isSliding;
	};

	// A wet pair adds its liquid: constants, bridge state and capillary force.
	struct WetPairState : DryPairState {
		Vector3r bridgeCoefs;
		Real     bridgeCoef3, volume, D0, F0, fCap, bridgeStart;
		long     bridgeStartIter;
		int      forceModel;
		bool     wet, hysteresis, bridge;
		BridgeCoefs coefs() const { return BridgeCoefs { bridgeCoefs[0], bridgeCoefs[1], bridgeCoefs[2], bridgeCoef3 }; }
	};

	template <> struct HasBridge<DryPairState> : std::false_type { };

	// A pair's state read from YADE's objects.
	template <class S> void adopt(S& s, const Interaction* I, const ScGeom& g, const CapillaryHertzPhys& p)
	{
		s.owner                  = I;
		s.kno                    = p.kno;
		s.kso                    = p.kso;
		s.tangensOfFrictionAngle = p.tangensOfFrictionAngle;
		s.dampingRatio           = p.dampingRatio;
		s.reducedMass            = p.reducedMass;
		s.shearForce             = p.shearForce;
		s.normalForce            = p.normalForce;
		s.normal                 = g.normal;
		s.contactPoint           = g.contactPoint;
		s.shearInc               = g.shearInc;
		s.penetrationDepth       = g.penetrationDepth;
		s.ks                     = p.ks;
		s.kn                     = p.kn;
		s.fElastic               = p.fElastic;
		s.fViscous               = p.fViscous;
		s.contactStart           = p.contactStart;
		s.contactStartIter       = p.contactStartIter;
		s.isContact              = p.isContact;
		s.isSliding              = p.isSliding;
		if constexpr (HasBridge<S>::value) {
			s.bridgeCoefs     = p.bridgeCoefs;
			s.bridgeCoef3     = p.bridgeCoef3;
			s.volume          = p.volume;
			s.D0              = p.D0;
			s.F0              = p.F0;
			s.fCap            = p.fCap;
			s.bridgeStart     = p.bridgeStart;
			s.bridgeStartIter = p.bridgeStartIter;
			s.forceModel      = p.forceModel;
			s.wet             = p.wet;
			s.hysteresis      = p.hysteresis;
			s.bridge          = p.bridge;
		}
	}

	// What the table changes of a pair, written back into YADE's objects (the constants
	// stay as they were). ScGeom's rotation axes are not written: they are private, and
	// only the step that computes them uses them.
	template <class S> void writeBack(const S& s, ScGeom& g, CapillaryHertzPhys& p)
	{
		g.normal           = s.normal;
		g.contactPoint     = s.contactPoint;
		g.shearInc         = s.shearInc;
		g.penetrationDepth = s.penetrationDepth;
		p.shearForce       = s.shearForce;
		p.normalForce      = s.normalForce;
		p.ks               = s.ks;
		p.kn               = s.kn;
		p.fElastic         = s.fElastic;
		p.fViscous         = s.fViscous;
		p.contactStart     = s.contactStart;
		p.contactStartIter = s.contactStartIter;
		p.isContact        = s.isContact;
		p.isSliding        = s.isSliding;
		if constexpr (HasBridge<S>::value) {
			p.fCap            = s.fCap;
			p.bridgeStart     = s.bridgeStart;
			p.bridgeStartIter = s.bridgeStartIter;
			p.bridge          = s.bridge;
		}
	}

	// The step's geometry of a real pair whose normal of the last step is ``s.normal``, from
	// gathered body state; updates the state's geometry as ScGeom would its own.
	// ``avoidGranularRatcheting`` as Ig2_Sphere_Sphere_ScGeom's.
	template <class S>
	PairGeometry pairGeometry(S& s, const BodySlot& b1, const BodySlot& b2, const Vector3r& shift2, const Vector3r& shiftVel, Real dt,
	                          bool avoidGranularRatcheting)
	{
		PairGeometry g;
		Vector3r     normal = (b2.position + shift2) - b1.position;
		const Real   norm   = normal.norm();
		normal /= norm;
		g.penetrationDepth = b1.radius + b2.radius - norm;
		g.contactPoint     = b1.position + (b1.radius - 0.5 * g.penetrationDepth) * normal;
		g.radius1          = b1.radius;
		g.radius2          = b2.radius;
		// ScGeom::precompute for a pair that is not new.
		g.orthonormalAxis = s.normal.cross(normal);
		const Real angle  = dt * 0.5 * s.normal.dot(b1.angularVelocity + b2.angularVelocity);
		g.twistAxis       = angle * s.normal;
		g.normal          = normal;
		Vector3r relativeVelocity;
		if (avoidGranularRatcheting) {
			const Real alpha = (g.radius1 + g.radius2) / (g.radius1 + g.radius2 - g.penetrationDepth);
			relativeVelocity = (b2.velocity - b1.velocity) * alpha + b2.angularVelocity.cross(-g.radius2 * g.normal)
			        - b1.angularVelocity.cross(g.radius1 * g.normal);
			relativeVelocity += alpha * shiftVel;
		} else {
			const Vector3r c1x = (g.contactPoint - b1.position);
			const Vector3r c2x = (g.contactPoint - (b2.position + shift2));
			relativeVelocity   = (b2.velocity + b2.angularVelocity.cross(c2x)) - (b1.velocity + b1.angularVelocity.cross(c1x));
			relativeVelocity += shiftVel;
		}
		relativeVelocity = relativeVelocity - g.normal.dot(relativeVelocity) * g.normal;
		g.shearInc       = relativeVelocity * dt;
		s.normal           = g.normal;
		s.contactPoint     = g.contactPoint;
		s.shearInc         = g.shearInc;
		s.penetrationDepth = g.penetrationDepth;
		return g;
	}

} // namespace pendular
} // namespace yade
