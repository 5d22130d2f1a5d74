#include "SimpleShearServo.hpp"
#include "PendularCapillary.hpp"

#include <core/Omega.hpp>
#include <core/Scene.hpp>
#include <core/State.hpp>
#include <pkg/common/NormShearPhys.hpp>

#include <sstream>
#ifdef YADE_OPENMP
#include <omp.h>
#endif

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

	// Sum f(acc, pair) over the real NormShearPhys pairs, in parallel with one accumulator
	// per thread (Acc: value-initialised, +=); dynamic_cast only when the phys class
	// changes (it costs as much as the rest of the loop).
	template <class Acc, class F> Acc reduceRealPairs(const Scene* scene, F&& f)
	{
		const bool  per    = scene->isPeriodic;
		const auto& bodies = *scene->bodies;
		auto&       intrs  = *scene->interactions;
		const long  n      = long(intrs.size());
#ifdef YADE_OPENMP
		std::vector<Acc> partial(omp_get_max_threads());
#pragma omp parallel
		{
			Acc& acc = partial[omp_get_thread_num()];
#else
		std::vector<Acc> partial(1);
		{
			Acc& acc = partial[0];
#endif
			int  lastType = -1;
			bool lastOk   = false;
#ifdef YADE_OPENMP
#pragma omp for schedule(static)
#endif
			for (long j = 0; j < n; ++j) {
				const Interaction* I = intrs[j].get();
				if (!I->isReal()) continue;
				const int type = I->phys->getClassIndex();
				if (type != lastType) {
					lastType = type;
					lastOk   = dynamic_cast<const NormShearPhys*>(I->phys.get()) != nullptr;
				}
				if (!lastOk) continue;
				Vector3r branch = bodies[I->getId2()]->state->pos - bodies[I->getId1()]->state->pos;
				if (per) branch += scene->cell->intrShiftPos(I->cellDist);
				f(acc, PairTerm { branch, I, static_cast<const NormShearPhys*>(I->phys.get()) });
			}
		}
		Acc total {};
		for (const auto& p : partial)
			total += p;
		return total;
	}

	struct Tensor {
		Matrix3r m = Matrix3r::Zero();
		Tensor&  operator+=(const Tensor& o)
		{
			m += o.m;
			return *this;
		}
	};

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

	struct PartSums {
		Matrix3r  contact = Matrix3r::Zero(), distant = Matrix3r::Zero(), cap = Matrix3r::Zero(), elastic = Matrix3r::Zero(),
		         viscous = Matrix3r::Zero(), tangential = Matrix3r::Zero();
		long      nContacts = 0, nDistant = 0, nReal = 0;
		PartSums& operator+=(const PartSums& o)
		{
			contact += o.contact;
			distant += o.distant;
			cap += o.cap;
			elastic += o.elastic;
			viscous += o.viscous;
			tangential += o.tangential;
			nContacts += o.nContacts;
			nDistant += o.nDistant;
			nReal += o.nReal;
			return *this;
		}
	};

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
	if (!(loopGain > 0 && loopGain <= 4)) throw std::invalid_argument("SimpleShearServo.loopGain must be in (0, 4]");
	if (!(math::isfinite(shearRate) && math::isfinite(compressionRate) && compressionRate >= 0))
		throw std::invalid_argument("SimpleShearServo: shearRate must be finite and compressionRate finite and >= 0");
	if (!scene->isPeriodic) throw std::invalid_argument("SimpleShearServo needs a periodic scene (O.periodic=True)");
}

Matrix3r SimpleShearServo::contactStress() const
{
	const auto s = reduceRealPairs<Tensor>(scene, [](Tensor& acc, const PairTerm& t) {
		acc.m += outer(t.phys->normalForce + t.phys->shearForce, t.branch);
	});
	return s.m / scene->cell->getVolume();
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
	const auto capIndex = CapillaryHertzPhys::getClassIndexStatic();
	const auto sums     = reduceRealPairs<ServoSums>(scene, [capIndex](ServoSums& acc, const PairTerm& t) {
                acc.contact += outer(t.phys->normalForce + t.phys->shearForce, t.branch);
                const Real b2   = t.branch[1] * t.branch[1];
                const Real arm2 = b2 * b2 / t.branch.squaredNorm(); // (n_2 b_2)^2
                acc.k += t.phys->kn * arm2;
                if (t.phys->getClassIndex() == capIndex) {
                        const auto* p = static_cast<const CapillaryHertzPhys*>(t.phys);
                        acc.c += pendular::dampingCoefficient(p->dampingRatio, p->reducedMass, p->kn) * arm2;
                }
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

boost::python::dict SimpleShearServo::stressParts() const
{
	const auto capIndex = CapillaryHertzPhys::getClassIndexStatic();
	const auto r        = reduceRealPairs<PartSums>(scene, [capIndex](PartSums& acc, const PairTerm& t) {
                ++acc.nReal;
                const Vector3r ft = t.phys->shearForce;
                acc.tangential += outer(ft, t.branch);
                if (t.phys->getClassIndex() == capIndex) {
                        const auto* p = static_cast<const CapillaryHertzPhys*>(t.phys);
                        // The law's unit normal (normalForce may point either way: attraction flips it).
                        const Vector3r& n = static_cast<const GenericSpheresContact*>(t.I->geom.get())->normal;
                        acc.elastic += outer(p->fElastic * n, t.branch);
                        acc.viscous += outer(p->fViscous * n, t.branch);
                        acc.cap += outer(p->fCap * n, t.branch);
                        if (p->isContact) ++acc.nContacts;
                        else if (p->bridge)
                                ++acc.nDistant;
                        (p->isContact ? acc.contact : acc.distant) += outer(t.phys->normalForce + ft, t.branch);
                } else {
                        acc.elastic += outer(t.phys->normalForce, t.branch);
                        acc.contact += outer(t.phys->normalForce + ft, t.branch);
                        ++acc.nContacts;
                }
        });
	const Matrix3r &contact = r.contact, &distant = r.distant, &cap = r.cap, &elastic = r.elastic, &viscous = r.viscous,
	               &tangential = r.tangential;
	const long nContacts = r.nContacts, nDistant = r.nDistant, nReal = r.nReal;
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
		if (!math::isfinite(s)) continue; // a diverged grain (FiniteStateGuard reports it) has no slice
		s -= math::floor(s);
		const int k = math::max(0, math::min(nSlices - 1, int(s * nSlices)));
		mv[k] += b->state->mass * scene->cell->bodyFluctuationVel(b->state->pos, b->state->vel, L)[0];
		m[k] += b->state->mass;
	}
	boost::python::list out;
	for (int k = 0; k < nSlices; ++k)
		out.append(m[k] > 0 ? mv[k] / m[k] : std::numeric_limits<Real>::quiet_NaN());
	return out;
}

} // namespace yade
