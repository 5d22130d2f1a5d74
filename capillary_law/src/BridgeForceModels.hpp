// Capillary bridge force models: stateless physics, one small struct per model.
//
// Each model precomputes its per-pair coefficients once (prepare), then gives the
// force at a gap h >= 0 (force; negative = attractive), the magnitude of its
// slope at contact (contactSlope, used by the time-step rule) and the bridge's
// potential energy at h, the integral of the force from h to the rupture distance
// D0 (potential, <= 0; energy tracking). A new bridge formula is one struct here and
// one line in BridgeModelRegistry.def.
#pragma once

#include <lib/base/Math.hpp>
#include <lib/high-precision/Constants.hpp>

#include "HertzMindlinForces.hpp"
#include <string>
#include <vector>

namespace yade {
namespace pendular {

	// What a model may use to prepare its coefficients for one pair.
	struct PairLiquid {
		Real r1, r2;   // sphere radii
		Real gamma;    // surface tension
		Real volume;   // bridge volume V
	};

	// Per-pair coefficients, meaning fixed by each model.
	struct BridgeCoefs {
		Real c0 = 0, c1 = 0, c2 = 0, c3 = 0;
	};

	// Diameter `a` of Eq. 4 generalised to unequal spheres: 4 R* (the harmonic-mean diameter),
	// R* = reducedRadius(r1, r2) the Derjaguin radius of the pair (a/4 for equal spheres),
	// which unequal spheres use in place of a/4 in F0 and in the gap term.
	inline Real effectiveDiameter(Real r1, Real r2) { return 4 * reducedRadius(r1, r2); }

	// Tensile strength at contact, F0 = pi Gamma a = 4 pi Gamma R* (perfect wetting).
	inline Real tensileStrength(Real gamma, Real aEff) { return Mathr::PI * gamma * aEff; }

	// Maugis law, written as -F0 (1 - h / sqrt(h^2 + s^2)) with s^2 the gap term times h^2:
	// identical to Eq. 4 for h > 0, exact -F0 at h = 0, and free of 1/h^2 overflow.
	inline Real maugisForce(Real h, Real F0, Real s2) { return -F0 * (1 - h / math::sqrt(h * h + s2)); }

	// Maugis law with the gap term V / (k pi R* h^2): k = 1 is the sphere-sphere form (the
	// radius form, 2V/(pi R h^2) = 4V/(pi a h^2) for equal spheres), k = 2 the form printed
	// in Khamseh et al. (2015), 2V/(pi a h^2). Coefficients: c0 = F0, c1 = s^2.
	template <int k> struct Maugis {
		static BridgeCoefs prepare(const PairLiquid& p)
		{
			const Real  rStar = reducedRadius(p.r1, p.r2);
			BridgeCoefs c;
			c.c0 = tensileStrength(p.gamma, effectiveDiameter(p.r1, p.r2));
			c.c1 = p.volume / (k * Mathr::PI * rStar);
			return c;
		}
		static Real force(Real h, const BridgeCoefs& c) { return maugisForce(h, c.c0, c.c1); }
		static Real contactSlope(const BridgeCoefs& c) { return c.c0 / math::sqrt(c.c1); }
		// Antiderivative of the force: -F0 (h - sqrt(h^2 + s^2)).
		static Real potential(Real h, Real D0, const BridgeCoefs& c)
		{
			const auto prim = [&c](Real x) { return -c.c0 * (x - math::sqrt(x * x + c.c1)); };
			return prim(D0) - prim(h);
		}
	};
	using MaugisSphere  = Maugis<1>; // "maugis", the default
	using MaugisPrinted = Maugis<2>; // "maugis_printed"

	// Soulie et al. (2006), zero contact angle: F = -pi Gamma sqrt(R1 R2) [C + exp(A h/R2 + B)],
	// R2 the larger radius, A = -1.1 (V/R2^3)^-0.53, B = -0.0082 ln(V/R2^3) + 0.48,
	// C = 0.0018 ln(V/R2^3) + 0.078. Coefficients: c0 = prefactor, c1 = A/R2, c2 = B, c3 = C.
	struct Soulie {
		static BridgeCoefs prepare(const PairLiquid& p);
		static Real        force(Real h, const BridgeCoefs& c) { return -c.c0 * (c.c3 + math::exp(c.c1 * h + c.c2)); }
		static Real        contactSlope(const BridgeCoefs& c) { return c.c0 * math::abs(c.c1) * math::exp(c.c2); }
		// Antiderivative of the force: -c0 (c3 h + exp(c1 h + c2) / c1).
		static Real potential(Real h, Real D0, const BridgeCoefs& c)
		{
			const auto prim = [&c](Real x) { return -c.c0 * (c.c3 * x + math::exp(c.c1 * x + c.c2) / c.c1); };
			return prim(D0) - prim(h);
		}
	};

	// "none": never asked for a force (its pairs are dry), in the registry for its name.
	struct Dry {
		static BridgeCoefs prepare(const PairLiquid&) { return BridgeCoefs {}; }
		static Real        force(Real, const BridgeCoefs&) { return 0; }
		static Real        contactSlope(const BridgeCoefs&) { return 0; }
		static Real        potential(Real, Real, const BridgeCoefs&) { return 0; }
	};

	struct BridgeModel {
		std::string name;
		std::string doc;
		BridgeCoefs (*prepare)(const PairLiquid&);
		Real (*force)(Real, const BridgeCoefs&);
		Real (*contactSlope)(const BridgeCoefs&);
		Real (*potential)(Real, Real, const BridgeCoefs&);
	};

	// Registry (BridgeModelRegistry.def); index 0 is "none" (dry).
	const std::vector<BridgeModel>& bridgeModels();

	// The registry's indices by name, in its order (model_none = 0, model_maugis, ...).
	enum BridgeModelIndex {
#define BRIDGE_MODEL(name, M, doc) model_##name,
#define RENAMED_MODEL(old, now)
#define DEFAULT_MODEL(name)
#include "BridgeModelRegistry.def"
#undef BRIDGE_MODEL
#undef RENAMED_MODEL
#undef DEFAULT_MODEL
	};

	// The force of the model at registry index ``index``, as bridgeModels()[index].force gives
	// it, but chosen by a switch the compiler can inline: the pass asks it for every bridge
	// every step (0 for an unknown index, as for "none").
	inline Real bridgeForce(int index, Real h, const BridgeCoefs& c)
	{
		switch (index) {
#define BRIDGE_MODEL(name, M, doc) \
	case model_##name: return M::force(h, c);
#define RENAMED_MODEL(old, now)
#define DEFAULT_MODEL(name)
#include "BridgeModelRegistry.def"
#undef BRIDGE_MODEL
#undef RENAMED_MODEL
#undef DEFAULT_MODEL
		}
		return 0;
	}
	// Index of a model by name, -1 when unknown.
	int bridgeModelIndex(const std::string& name);
	// "none, maugis, ..." for error messages and docs.
	std::string bridgeModelNames();
	// Names that were renamed: the current name for an old one, or "" when `name` is not an old name.
	std::string renamedBridgeModel(const std::string& name);
	// The model a wet scene gets unless told otherwise (the registry's DEFAULT_MODEL).
	std::string defaultBridgeModel();

	// Counts the edits of pair objects from outside a step (the liquid changed through
	// Ip2_FrictMat_FrictMat_CapillaryHertzPhys::updateLiquid*): PendularLoop reads its table
	// from the objects again when it changed.
	long pairEdits();
	void notePairEdit();
	// Counts the sync points PendularSync met: after one, Python may have changed the bodies,
	// so what the engines kept of them from the step before (the gathered body state, the
	// integrator's check of the bodies) is not to be trusted.
	long syncEpoch();
	void noteSyncPoint();

} // namespace pendular
} // namespace yade
