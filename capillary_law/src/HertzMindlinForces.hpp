// Hertz-Mindlin contact mechanics as stateless functions (normal, tangential, damping).
#pragma once

#include <lib/base/Math.hpp>

namespace yade {
namespace pendular {

	// Reduced radius R* = R1 R2 / (R1 + R2) (the Derjaguin radius of the capillary bridge too).
	inline Real reducedRadius(Real r1, Real r2) { return r1 * r2 / (r1 + r2); }

	// Hertz prefactor k with F_N = k h^(3/2): k = 4/3 E* sqrt(R*), 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2.
	// Equal spheres of diameter a: k = Et sqrt(a)/3 with Et = E/(1-nu^2) (Eq. 2).
	inline Real hertzPrefactor(Real E1, Real nu1, Real E2, Real nu2, Real r1, Real r2)
	{
		const Real Estar = 1 / ((1 - nu1 * nu1) / E1 + (1 - nu2 * nu2) / E2);
		return 4. / 3. * Estar * math::sqrt(reducedRadius(r1, r2));
	}

	// Mindlin prefactor k_t with K_T = k_t sqrt(h): k_t = 8 G* sqrt(R*), 1/G* = (2-nu1)/G1 + (2-nu2)/G2.
	// For one material K_T/K_N = (2-2nu)/(2-nu).
	inline Real mindlinPrefactor(Real E1, Real nu1, Real E2, Real nu2, Real r1, Real r2)
	{
		const Real G1 = E1 / (2 * (1 + nu1)), G2 = E2 / (2 * (1 + nu2));
		const Real Gstar = 1 / ((2 - nu1) / G1 + (2 - nu2) / G2);
		return 8 * Gstar * math::sqrt(reducedRadius(r1, r2));
	}

	inline Real hertzForce(Real k, Real h) { return k * h * math::sqrt(h); }
	// Elastic energy of a Hertz contact, the integral of the force: 2/5 k h^(5/2).
	inline Real hertzEnergy(Real k, Real h) { return 0.4 * k * h * h * math::sqrt(h); }
	// Elastic energy of the tangential spring, |ft|^2 / (2 K_T) (0 without stiffness).
	inline Real tangentialEnergy(const Vector3r& ft, Real k) { return k > 0 ? ft.squaredNorm() / (2 * k) : 0; }
	// Tangent normal stiffness dF_N/dh.
	inline Real hertzStiffness(Real k, Real h) { return 1.5 * k * math::sqrt(h); }
	// Tangent normal stiffness at force F: K_N = 3/2 k^(2/3) F^(1/3).
	inline Real hertzStiffnessAtForce(Real k, Real F) { return 1.5 * math::pow(k, 2. / 3.) * math::cbrt(F); }

	// Elastic energy of the tangential spring ft lost when its stiffness goes from kOld to
	// kNew (before updateTangentialForce rescales it): by the rescaling when the stiffness drops, by a
	// stiffer spring at the same force when it rises. Only needed for energy tracking.
	inline Real stiffnessChangeLoss(const Vector3r& ft, Real kOld, Real kNew)
	{
		const Real before = tangentialEnergy(ft, kOld);
		return kNew < kOld ? before * (1 - kNew / kOld) : before - tangentialEnergy(ft, kNew);
	}

	// Sliding dissipates the Coulomb force times the plastic slip (|trial| - limit)/K_T, the
	// work the grains do against friction (the spring's energy would overstate it by
	// K_T du^2/2 where one step's K_T du is not small against the limit).
	struct TangentialUpdate {
		bool sliding  = false;
		Real slipLoss = 0;
	};

	// Incremental tangential force. ft is the previous force already carried with the
	// contact frame; when the stiffness drops (normal unloading) it is first scaled by
	// kNew/kOld (Agnolin & Roux 2007), so that no closed cycle creates elastic energy;
	// then the elastic increment -kNew du; then the Coulomb limit |ft| <= limit.
	inline TangentialUpdate updateTangentialForce(Vector3r& ft, Real kOld, Real kNew, const Vector3r& du, Real limit)
	{
		if (kNew < kOld) ft *= kNew / kOld;
		ft -= kNew * du;
		const Real f2 = ft.squaredNorm();
		if (f2 <= limit * limit) return {};
		const Real f = math::sqrt(f2);
		ft *= limit / f;
		return { true, kNew > 0 ? (f - limit) * limit / kNew : 0 };
	}

	// Normal viscous force (positive = repulsive) for an approach velocity vApproach,
	// c_n = 2 zeta sqrt(m* K_N): zeta is the fraction of the critical damping of the
	// contact's current tangent stiffness.
	inline Real dampingCoefficient(Real zeta, Real mReduced, Real kn) { return 2 * zeta * math::sqrt(mReduced * kn); }
	inline Real viscousForce(Real zeta, Real mReduced, Real kn, Real vApproach) { return dampingCoefficient(zeta, mReduced, kn) * vApproach; }

} // namespace pendular
} // namespace yade
