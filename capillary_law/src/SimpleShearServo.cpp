#include "SimpleShearServo.hpp"
#include "SphereNewtonIntegrator.hpp"
#include "PairSums.hpp"
#include "PendularCapillary.hpp"
#include "PendularLoop.hpp"

#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>

#include <sstream>

namespace yade {

YADE_PLUGIN((SimpleShearServo));
CREATE_LOGGER(SimpleShearServo);

namespace {
	struct ServoSums {
		Matrix3r   contact = Matrix3r::Zero();
		Real       k = 0, c = 0;
		ServoSums& operator+=(const ServoSums& o)
		{
			contact += o.contact;
			k += o.k;
			c += o.c;
			return *this;
		}
	};

} // namespace

void SimpleShearServo::checkParameters() const
{
	const std::pair<const char*, Real> positive[] = {
		{ "pressure", pressure }, { "gain", gain }, { "maxStrainRate", maxStrainRate }, { "interval", Real(interval) }, { "relaxation", relaxation }
	};
	for (const auto& p : positive)
		if (!(math::isfinite(p.second) && p.second > 0)) {
			std::ostringstream s;
			s << "SimpleShearServo." << p.first << " must be finite and > 0, got " << p.second;
			throw std::invalid_argument(s.str());
		}
	if (!(relaxation <= 1)) throw std::invalid_argument("SimpleShearServo.relaxation must be in (0, 1]");
	if (!(loopGain > 0 && loopGain <= 4)) throw std::invalid_argument("SimpleShearServo.loopGain must be in (0, 4]");
	if (!(math::isfinite(shearRate) && math::isfinite(compressionRate) && compressionRate >= 0))
		throw std::invalid_argument("SimpleShearServo: shearRate must be finite and compressionRate finite and >= 0");
	if (!scene->isPeriodic) throw std::invalid_argument("SimpleShearServo needs a periodic scene (O.periodic=True)");
}

Matrix3r SimpleShearServo::contactStress() const
{
	const auto s = pairsums::reduceRealPairs<pairsums::Tensor>(scene, [](pairsums::Tensor& acc, const pairsums::PairTerm& t) {
		acc.m += pairsums::outer(t.phys->normalForce + t.phys->shearForce, t.branch);
	});
	return s.m / scene->cell->getVolume();
}

Matrix3r SimpleShearServo::kineticStress() const
{
	// From SphereNewtonIntegrator's copy of the bodies where it holds State back (State is
	// not written every step for the servo), else from State.
	Matrix3r s;
	for (const auto& e : scene->engines)
		if (auto* newton = dynamic_cast<SphereNewtonIntegrator*>(e.get()))
			if (newton->kineticStress(s)) return s;
	return pairsums::kineticStress(scene);
}

const ServoPairSums* SimpleShearServo::loopSums() const
{
	for (const auto& e : scene->engines)
		if (const auto* loop = dynamic_cast<const PendularLoop*>(e.get()))
			return loop->servoSums.iter == scene->iter ? &loop->servoSums : nullptr;
	return nullptr;
}

void SimpleShearServo::action()
{
	// PendularLoop sums over the pairs for the servo in its own pass on the steps the servo
	// needs them; with another loop the servo sums by itself.
	const ServoPairSums* fromLoop = loopSums();
	if (scene->trackEnergy) {
		// The cell's power on the grains, V sigma:L (tension positive, kinetic part included),
		// with the gradient this step deformed the cell with; negative: energy in (YADE's sign).
		const Matrix3r s = (fromLoop ? Matrix3r(fromLoop->contact / scene->cell->getVolume()) : contactStress()) + kineticStress();
		scene->energy->add(-s.cwiseProduct(scene->cell->velGrad).sum() * scene->cell->getVolume() * scene->dt, "cellWork",
		                   cellWorkIx, /*reset*/ false);
	}
	if (!isotropic) strain += shearRate * scene->dt;
	if (scene->iter - lastUpdate < interval) return;
	lastUpdate = scene->iter;
	checkParameters();
	// Contact stress, and the network's instantaneous answers to an affine D_22: elastic
	// d(sigma_22)/dt = stiffness * D_22, viscous sigma_22 = viscosity * D_22.
	const auto capIndex = CapillaryHertzPhys::getClassIndexStatic();
	const auto sums = fromLoop ? ServoSums { fromLoop->contact, fromLoop->k, fromLoop->c }
	                           : pairsums::reduceRealPairs<ServoSums>(scene, [capIndex](ServoSums& acc, const pairsums::PairTerm& t) {
                Real damping = 0; // only the plugin's pairs have dashpots
                if (t.phys->getClassIndex() == capIndex) {
                        const auto* p = static_cast<const CapillaryHertzPhys*>(t.phys);
                        damping       = pendular::dampingCoefficient(p->dampingRatio, p->reducedMass, p->kn);
                }
                pairsums::addServoTerm(acc, t.phys->normalForce + t.phys->shearForce, t.branch, t.phys->kn, damping);
        });
	const Matrix3r& contact = sums.contact;
	const Real      k = sums.k, c = sums.c;
	const Real V = scene->cell->getVolume();
	stress       = contact / V + kineticStress();
	// Envelopes: jump up at once, decay over ~1000 updates. A cap that followed the
	// instantaneous stiffness would weigh positive errors (dense moments, stiff) less
	// than negative ones and bias the mean stress upwards.
	stiffness = math::max(k / V, stiffness * (1 - envelopeDecay));
	viscosity = math::max(c / V, viscosity * (1 - envelopeDecay));
	const Real p    = isotropic ? -stress.trace() / 3 : -stress(1, 1);
	const Real e    = (p - pressure) / pressure;
	// Caps that keep both loops stable (see the class documentation).
	const Real G    = math::min(gain, loopGain * pressure / (stiffness * scene->dt * interval + 1e-300));
	const Real beta = math::min(relaxation, 0.5 / (1 + G * viscosity / pressure));
	Real       rate = G * e;
	if (isotropic && p < pressure) rate -= compressionRate * (1 - p / pressure);
	strainRate += beta * (rate - strainRate);
	strainRate  = math::max(-maxStrainRate, math::min(maxStrainRate, strainRate));
	stressError = e;
	Matrix3r L  = Matrix3r::Zero();
	if (isotropic) L = strainRate * Matrix3r::Identity();
	else {
		L(0, 1) = shearRate;
		L(1, 1) = strainRate;
	}
	scene->cell->nextVelGrad = L;
	// Newton applies nextVelGrad only when it is non-zero or flagged as changed.
	scene->cell->velGradChanged = true;
}

} // namespace yade
