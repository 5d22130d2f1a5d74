// PendularLoop's pair table: every pair of the interaction container in flat arrays, the
// real pairs' state beside them (their constants in a few shared pair classes), and the
// per-step geometry computed from gathered body state. What lives here is the state of
// the pairs between two sync points; YADE's ScGeom and CapillaryHertzPhys objects get it
// back at each (PendularLoop::sync).
#pragma once

#include "PendularCapillary.hpp"

#include <core/Interaction.hpp>
#include <pkg/dem/ScGeom.hpp>

#include <deque>
#include <type_traits>
#include <vector>

namespace yade {
namespace pendular {

	// Whether a pair state carries a liquid bridge (a dry table's states do not).
	template <class P> struct HasBridge : std::true_type { };

	// A pair's constants (stiffness prefactors, friction, damping, liquid): the phys itself
	// for YADE's objects; a table state points to its pair class (below).
	inline const CapillaryHertzPhys& constantsOf(const CapillaryHertzPhys& p) { return p; }
	// The normal force, kept by YADE's phys; a table state recomputes it where needed.
	inline void setNormalForce(CapillaryHertzPhys& p, const Vector3r& f) { p.normalForce = f; }

	// One pair of the container, in the container's order: what the distance check of a
	// potential pair reads, and where a real pair's state is.
	struct TableEntry {
		Interaction* I;
		Body::id_t   id1, id2;
		Vector3i     cellDist;
		int          slot = -1;    // its state's index, kept when the pair ends (-1: never real in this table)
		float        clear = -1;   // a potential pair apart by more than the bodies can move while PendularLoop's reach stays below this
		bool         real = false; // a real pair (its state at ``slot``), else a potential one
	};

	// A body as the loop reads it, gathered once per step.
	struct BodySlot {
		enum Kind : char { sphere, missing, shapeless, other } kind = missing;
		Vector3r position, velocity, angularVelocity;
		Real     radius = 0;
	};

	// The geometry of a real pair this step (the fields the law reads, under ScGeom's names).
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

	// What a pair keeps for its life: stiffness prefactors, friction, damping and, wet, its
	// liquid. Equal spheres of one material share one class: a table holds a few. The one
	// list of a class's fields, X(type, name), each named as in CapillaryHertzPhys: the
	// structs, classOf and sameClass are written from it.
#define PENDULAR_DRY_CLASS_FIELDS(X) X(Real, kno) X(Real, kso) X(Real, tangensOfFrictionAngle) X(Real, dampingRatio) X(Real, reducedMass)
#define PENDULAR_WET_CLASS_FIELDS(X)                                                                                                       \
	X(Vector3r, bridgeCoefs) X(Real, bridgeCoef3) X(Real, volume) X(Real, D0) X(Real, F0) X(int, forceModel) X(bool, wet) X(bool, hysteresis)
#define PENDULAR_DECLARE_FIELD(type, name) type name;
	struct DryPairClass {
		PENDULAR_DRY_CLASS_FIELDS(PENDULAR_DECLARE_FIELD)
	};
	struct WetPairClass : DryPairClass {
		PENDULAR_WET_CLASS_FIELDS(PENDULAR_DECLARE_FIELD)
		BridgeCoefs coefs() const { return BridgeCoefs { bridgeCoefs[0], bridgeCoefs[1], bridgeCoefs[2], bridgeCoef3 }; }
	};
#undef PENDULAR_DECLARE_FIELD

	// What changes: the contact (and, wet, the bridge) state, and the normal of the last step.
	struct DryPairState {
		using Class = DryPairClass;
		const DryPairClass* cls;
		Vector3r            shearForce, normal;
		Real                ks, kn, fElastic, fViscous, contactStart;
		long                contactStartIter;
		bool                isContact, isSliding;
	};
	struct WetPairState : DryPairState {
		using Class = WetPairClass;
		Real fCap, bridgeStart;
		long bridgeStartIter;
		bool bridge;
	};

	template <> struct HasBridge<DryPairState> : std::false_type { };

	inline const DryPairClass& constantsOf(const DryPairState& s) { return *s.cls; }
	inline const WetPairClass& constantsOf(const WetPairState& s) { return *static_cast<const WetPairClass*>(s.cls); }
	inline void                setNormalForce(DryPairState&, const Vector3r&) { } // recomputed where needed: normalForce()

	template <class S> Real capillaryForce(const S& s)
	{
		if constexpr (HasBridge<S>::value) return s.fCap;
		else
			return 0;
	}
	// The normal force the law applied, as it computed it.
	template <class S> Vector3r normalForce(const S& s) { return (s.fElastic + s.fViscous + capillaryForce(s)) * s.normal; }

	// A phys's constants, as a pair class; two classes equal field by field.
#define PENDULAR_COPY_FIELD(type, name) c.name = p.name;
#define PENDULAR_SAME_FIELD(type, name) &&a.name == b.name
	inline DryPairClass classOf(const CapillaryHertzPhys& p, const DryPairClass*)
	{
		DryPairClass c;
		PENDULAR_DRY_CLASS_FIELDS(PENDULAR_COPY_FIELD)
		return c;
	}
	inline WetPairClass classOf(const CapillaryHertzPhys& p, const WetPairClass*)
	{
		WetPairClass c;
		static_cast<DryPairClass&>(c) = classOf(p, static_cast<const DryPairClass*>(nullptr));
		PENDULAR_WET_CLASS_FIELDS(PENDULAR_COPY_FIELD)
		return c;
	}
	inline bool sameClass(const DryPairClass& a, const DryPairClass& b) { return true PENDULAR_DRY_CLASS_FIELDS(PENDULAR_SAME_FIELD); }
	inline bool sameClass(const WetPairClass& a, const WetPairClass& b)
	{
		return sameClass(static_cast<const DryPairClass&>(a), static_cast<const DryPairClass&>(b)) PENDULAR_WET_CLASS_FIELDS(PENDULAR_SAME_FIELD);
	}
#undef PENDULAR_COPY_FIELD
#undef PENDULAR_SAME_FIELD

	// The pair classes of a table, looked up by value when a pair joins it. A deque: states
	// point into it, and it grows (under a lock) while the loop runs.
	template <class C> struct PairClasses {
		std::deque<C> all;
		const C*      find(const C& c)
		{
			for (const auto& k : all)
				if (sameClass(k, c)) return &k;
			all.push_back(c);
			return &all.back();
		}
	};

	// The fields a table state of type S and CapillaryHertzPhys share by name, copied either
	// way (adopt reads them from the objects, writeBack writes them there).
	template <class S, class From, class To> void copySharedState(const From& f, To& t)
	{
		t.shearForce       = f.shearForce;
		t.ks               = f.ks;
		t.kn               = f.kn;
		t.fElastic         = f.fElastic;
		t.fViscous         = f.fViscous;
		t.contactStart     = f.contactStart;
		t.contactStartIter = f.contactStartIter;
		t.isContact        = f.isContact;
		t.isSliding        = f.isSliding;
		if constexpr (HasBridge<S>::value) {
			t.fCap            = f.fCap;
			t.bridgeStart     = f.bridgeStart;
			t.bridgeStartIter = f.bridgeStartIter;
			t.bridge          = f.bridge;
		}
	}

	// A pair's state read from YADE's objects (its class looked up in ``classes``).
	template <class S> void adopt(S& s, const CapillaryHertzPhys& p, const ScGeom& g, PairClasses<typename S::Class>& classes)
	{
		s.cls              = classes.find(classOf(p, static_cast<const typename S::Class*>(nullptr)));
		s.normal = g.normal;
		copySharedState<S>(p, s);
	}

	// The geometry of a pair from gathered body state, as Ig2_Sphere_Sphere_ScGeom::go and
	// ScGeom::precompute compute it, in three parts. First what the law reads of every pair:
	// the normal and the overlap (negative apart).
	inline PairGeometry separation(const BodySlot& b1, const BodySlot& b2, const Vector3r& shift2)
	{
		PairGeometry g {};
		Vector3r     normal = (b2.position + shift2) - b1.position;
		const Real   norm   = normal.norm();
		normal /= norm;
		g.penetrationDepth = b1.radius + b2.radius - norm;
		g.radius1          = b1.radius;
		g.radius2          = b2.radius;
		g.normal           = normal;
		return g;
	}

	// Then the contact point and the shear increment (``avoidGranularRatcheting`` as the
	// functor's), which the law reads of a touching pair only.
	inline void addContactGeometry(PairGeometry& g, const BodySlot& b1, const BodySlot& b2, const Vector3r& shift2, const Vector3r& shiftVel,
	                               Real dt, bool avoidGranularRatcheting)
	{
		g.contactPoint = b1.position + (b1.radius - 0.5 * g.penetrationDepth) * g.normal;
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
	}

	// And, for a real pair whose normal of the last step is ``previousNormal``, the rotation of
	// its contact frame since then (the law rotates a touching pair's shear force with it).
	inline void addFrameRotation(PairGeometry& g, const Vector3r& previousNormal, const BodySlot& b1, const BodySlot& b2, Real dt)
	{
		g.orthonormalAxis = previousNormal.cross(g.normal);
		const Real angle  = dt * 0.5 * previousNormal.dot(b1.angularVelocity + b2.angularVelocity);
		g.twistAxis       = angle * previousNormal;
	}

	// All but the frame's rotation: what a sync point writes into ScGeom.
	inline PairGeometry currentGeometry(const BodySlot& b1, const BodySlot& b2, const Vector3r& shift2, const Vector3r& shiftVel, Real dt,
	                                    bool avoidGranularRatcheting)
	{
		PairGeometry g = separation(b1, b2, shift2);
		addContactGeometry(g, b1, b2, shift2, shiftVel, dt, avoidGranularRatcheting);
		return g;
	}

	// A pair's state written back into YADE's objects with ``g``, its geometry of the step
	// (the constants stay as they were; ScGeom's rotation axes, private and used only within
	// the step that computes them, are not written).
	template <class S> void writeBack(const S& s, const PairGeometry& g, ScGeom& sg, CapillaryHertzPhys& p)
	{
		sg.normal           = s.normal;
		sg.contactPoint     = g.contactPoint;
		sg.shearInc         = g.shearInc;
		sg.penetrationDepth = g.penetrationDepth;
		p.normalForce       = normalForce(s);
		copySharedState<S>(s, p);
	}

} // namespace pendular
} // namespace yade
