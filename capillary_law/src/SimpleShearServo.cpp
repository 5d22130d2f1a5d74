#include "SimpleShearServo.hpp"
#include "PendularCapillary.hpp"

#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>
#include <pkg/common/NormShearPhys.hpp>

#include <sstream>

namespace yade {

YADE_PLUGIN((SimpleShearServo));
CREATE_LOGGER(SimpleShearServo);

namespace {
	// f (x) (x1 - x2) for the force f on body 2: YADE's tension-positive sign.
	struct PairTerm {
		Vector3r            branch; // x2 - x1 across the periodic boundary
		const Interaction*  I;
		const NormShearPhys* phys;
	};

	// NormShearPhys pairs, dynamic_cast only when the phys class changes (it costs as much
	// as the rest of the loop).
	template <class F> void forEachRealPair(const Scene* scene, F&& f)
	{
		const bool per       = scene->isPeriodic;
		const auto& bodies   = *scene->bodies;
		int         lastType = -1;
		bool        lastOk   = false;
		for (const auto& I : *scene->interactions) {
			if (!I->isReal()) continue;
			const int type = I->phys->getClassIndex();
			if (type != lastType) {
				lastType = type;
				lastOk   = dynamic_cast<const NormShearPhys*>(I->phys.get()) != nullptr;
			}
			if (!lastOk) continue;
			Vector3r branch = bodies[I->getId2()]->state->pos - bodies[I->getId1()]->state->pos;
			if (per) branch += scene->cell->intrShiftPos(I->cellDist);
			f(PairTerm { branch, I.get(), static_cast<const NormShearPhys*>(I->phys.get()) });
		}
	}

	Matrix3r outer(const Vector3r& f, const Vector3r& branch) { return -f * branch.transpose(); }
}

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
	if (!(math::isfinite(shearRate) && math::isfinite(compressionRate) && compressionRate >= 0))
		throw std::invalid_argument("SimpleShearServo: shearRate must be finite and compressionRate finite and >= 0");
	if (!scene->isPeriodic) throw std::invalid_argument("SimpleShearServo needs a periodic scene (O.periodic=True)");
}

Matrix3r SimpleShearServo::contactStress() const
{
	Matrix3r s = Matrix3r::Zero();
	forEachRealPair(scene, [&](const PairTerm& t) { s += outer(t.phys->normalForce + t.phys->shearForce, t.branch); });
	return s / scene->cell->getVolume();
}

Matrix3r SimpleShearServo::kineticStress() const
{
	Matrix3r       s = Matrix3r::Zero();
	const Matrix3r& L = scene->cell->prevVelGrad;
	for (const auto& b : *scene->bodies) {
		if (!b || b->isClumpMember()) continue;
		const Vector3r v = scene->cell->bodyFluctuationVel(b->state->pos, b->state->vel, L);
		s -= b->state->mass * v * v.transpose();
	}
	return s / scene->cell->getVolume();
}

void SimpleShearServo::action()
{
	if (!isotropic) strain += shearRate * scene->dt;
	if (scene->iter - lastUpdate < interval) return;
	lastUpdate = scene->iter;
	checkParameters();
	// Contact stress, and the network's instantaneous answers to an affine D_22: elastic
	// d(sigma_22)/dt = stiffness * D_22, viscous sigma_22 = viscosity * D_22.
	Matrix3r   contact = Matrix3r::Zero();
	Real       k = 0, c = 0;
	const auto capIndex = CapillaryHertzPhys::getClassIndexStatic();
	forEachRealPair(scene, [&](const PairTerm& t) {
		contact += outer(t.phys->normalForce + t.phys->shearForce, t.branch);
		const Real b2   = t.branch[1] * t.branch[1];
		const Real arm2 = b2 * b2 / t.branch.squaredNorm(); // (n_2 b_2)^2
		k += t.phys->kn * arm2;
		if (t.phys->getClassIndex() == capIndex) {
			const auto* p = static_cast<const CapillaryHertzPhys*>(t.phys);
			c += 2 * p->dampingRatio * math::sqrt(p->reducedMass * p->kn) * arm2;
		}
	});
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
	const Real G    = math::min(gain, pressure / (stiffness * scene->dt * interval + 1e-300));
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

boost::python::dict SimpleShearServo::stressParts() const
{
	Matrix3r   contact = Matrix3r::Zero(), distant = Matrix3r::Zero();
	Matrix3r   cap = Matrix3r::Zero(), elastic = Matrix3r::Zero(), viscous = Matrix3r::Zero(), tangential = Matrix3r::Zero();
	long       nContacts = 0, nDistant = 0, nReal = 0;
	const auto capIndex  = CapillaryHertzPhys::getClassIndexStatic();
	forEachRealPair(scene, [&](const PairTerm& t) {
		++nReal;
		const Vector3r ft = t.phys->shearForce;
		tangential += outer(ft, t.branch);
		if (t.phys->getClassIndex() == capIndex) {
			const auto*    p = static_cast<const CapillaryHertzPhys*>(t.phys);
			// The law's unit normal (normalForce may point either way: attraction flips it).
			const Vector3r& n = static_cast<const GenericSpheresContact*>(t.I->geom.get())->normal;
			elastic += outer(p->fElastic * n, t.branch);
			viscous += outer(p->fViscous * n, t.branch);
			cap += outer(p->fCap * n, t.branch);
			if (p->isContact) ++nContacts;
			else if (p->bridge) ++nDistant;
			(p->isContact ? contact : distant) += outer(t.phys->normalForce + ft, t.branch);
		} else {
			elastic += outer(t.phys->normalForce, t.branch);
			contact += outer(t.phys->normalForce + ft, t.branch);
			++nContacts;
		}
	});
	const Real           V = scene->cell->getVolume();
	boost::python::dict  d;
	d["contact"]    = Matrix3r(contact / V);
	d["distant"]    = Matrix3r(distant / V);
	d["kinetic"]    = kineticStress();
	d["capillary"]  = Matrix3r(cap / V);
	d["elastic"]    = Matrix3r(elastic / V);
	d["viscous"]    = Matrix3r(viscous / V);
	d["tangential"] = Matrix3r(tangential / V);
	d["nContacts"]  = nContacts;
	d["nDistant"]   = nDistant;
	d["nReal"]      = nReal;
	d["volume"]     = V;
	return d;
}

boost::python::list SimpleShearServo::velocityProfile(int nSlices) const
{
	if (nSlices < 1) throw std::invalid_argument("velocityProfile: nSlices must be >= 1");
	std::vector<Real> mv(nSlices, 0), m(nSlices, 0);
	const Matrix3r    inv = scene->cell->hSize.inverse();
	const Matrix3r&   L   = scene->cell->prevVelGrad;
	for (const auto& b : *scene->bodies) {
		if (!b || b->isClumpMember()) continue;
		Real s = (inv * b->state->pos)[1];
		s -= math::floor(s);
		const int k = math::min(nSlices - 1, int(s * nSlices));
		mv[k] += b->state->mass * scene->cell->bodyFluctuationVel(b->state->pos, b->state->vel, L)[0];
		m[k] += b->state->mass;
	}
	boost::python::list out;
	for (int k = 0; k < nSlices; ++k)
		out.append(m[k] > 0 ? mv[k] / m[k] : std::numeric_limits<Real>::quiet_NaN());
	return out;
}

} // namespace yade
