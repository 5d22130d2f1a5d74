#include "ShearMeasurement.hpp"
#include "PairSums.hpp"
#include "PendularCapillary.hpp"

#include <core/Omega.hpp>

#include <array>

namespace yade {

YADE_PLUGIN((ShearMeasurement));

namespace {
	// The parts, in the order and under the keys of StressParts.def.
	enum Part : int {
#define STRESS_PART(key, doc) key,
#include "StressParts.def"
#undef STRESS_PART
		nParts
	};
	const char* const partKeys[] = {
#define STRESS_PART(key, doc) #key,
#include "StressParts.def"
#undef STRESS_PART
	};

	struct PartSums {
		std::array<Matrix3r, nParts> part;
		long                         nContacts = 0, nDistant = 0, nBridges = 0, nReal = 0;
		PartSums() { part.fill(Matrix3r::Zero()); }
		PartSums& operator+=(const PartSums& o)
		{
			for (int k = 0; k < nParts; ++k)
				part[k] += o.part[k];
			nContacts += o.nContacts;
			nDistant += o.nDistant;
			nBridges += o.nBridges;
			nReal += o.nReal;
			return *this;
		}
	};


	const Scene* currentScene()
	{
		const Scene* scene = Omega::instance().getScene().get();
		if (!scene || !scene->isPeriodic) throw std::invalid_argument("ShearMeasurement needs a periodic scene (O.periodic=True)");
		return scene;
	}
} // namespace

boost::python::dict ShearMeasurement::stressParts() const
{
	const Scene* scene = currentScene();
	const auto capIndex = CapillaryHertzPhys::getClassIndexStatic();
	const auto r        = pairsums::reduceRealPairs<PartSums>(scene, [capIndex](PartSums& acc, const pairsums::PairTerm& t) {
                ++acc.nReal;
                const Vector3r ft = t.phys->shearForce;
                acc.part[tangential] += pairsums::outer(ft, t.branch);
                if (t.phys->getClassIndex() == capIndex) {
                        const auto* p = static_cast<const CapillaryHertzPhys*>(t.phys);
                        // The law's unit normal (normalForce may point either way: attraction flips it).
                        const Vector3r& n = static_cast<const GenericSpheresContact*>(t.I->geom.get())->normal;
                        acc.part[elastic] += pairsums::outer(p->fElastic * n, t.branch);
                        acc.part[viscous] += pairsums::outer(p->fViscous * n, t.branch);
                        acc.part[capillary] += pairsums::outer(p->fCap * n, t.branch);
                        if (p->isContact) ++acc.nContacts;
                        else if (p->bridge)
                                ++acc.nDistant;
                        if (p->bridge) ++acc.nBridges;
                        acc.part[p->isContact ? contact : distant] += pairsums::outer(t.phys->normalForce + ft, t.branch);
                } else {
                        acc.part[elastic] += pairsums::outer(t.phys->normalForce, t.branch);
                        acc.part[contact] += pairsums::outer(t.phys->normalForce + ft, t.branch);
                        ++acc.nContacts;
                }
        });
	const Real          V = scene->cell->getVolume();
	boost::python::dict d;
	for (int k = 0; k < nParts; ++k)
		d[partKeys[k]] = k == kinetic ? pairsums::kineticStress(scene) : Matrix3r(r.part[k] / V);
	d["nContacts"] = r.nContacts;
	d["nDistant"]  = r.nDistant;
	d["nBridges"]  = r.nBridges;
	d["nReal"]     = r.nReal;
	d["volume"]    = V;
	return d;
}

long ShearMeasurement::bridgeCount() const
{
	const Scene* scene    = currentScene();
	const auto   capIndex = CapillaryHertzPhys::getClassIndexStatic();
	long         n        = 0;
	for (const auto& I : *scene->interactions)
		if (I->isReal() && I->phys->getClassIndex() == capIndex && static_cast<const CapillaryHertzPhys*>(I->phys.get())->bridge) ++n;
	return n;
}

boost::python::list ShearMeasurement::velocityProfile(int nSlices) const
{
	const Scene* scene = currentScene();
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
