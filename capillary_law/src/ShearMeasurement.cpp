#include "ShearMeasurement.hpp"
#include "PairSums.hpp"
#include "PendularCapillary.hpp"

#include <core/Omega.hpp>

namespace yade {

YADE_PLUGIN((ShearMeasurement));

namespace {
	struct PartSums {
		Matrix3r  contact = Matrix3r::Zero(), distant = Matrix3r::Zero(), cap = Matrix3r::Zero(), elastic = Matrix3r::Zero(),
		         viscous = Matrix3r::Zero(), tangential = Matrix3r::Zero();
		long      nContacts = 0, nDistant = 0, nBridges = 0, nReal = 0;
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
                acc.tangential += pairsums::outer(ft, t.branch);
                if (t.phys->getClassIndex() == capIndex) {
                        const auto* p = static_cast<const CapillaryHertzPhys*>(t.phys);
                        // The law's unit normal (normalForce may point either way: attraction flips it).
                        const Vector3r& n = static_cast<const GenericSpheresContact*>(t.I->geom.get())->normal;
                        acc.elastic += pairsums::outer(p->fElastic * n, t.branch);
                        acc.viscous += pairsums::outer(p->fViscous * n, t.branch);
                        acc.cap += pairsums::outer(p->fCap * n, t.branch);
                        if (p->isContact) ++acc.nContacts;
                        else if (p->bridge)
                                ++acc.nDistant;
                        if (p->bridge) ++acc.nBridges;
                        (p->isContact ? acc.contact : acc.distant) += pairsums::outer(t.phys->normalForce + ft, t.branch);
                } else {
                        acc.elastic += pairsums::outer(t.phys->normalForce, t.branch);
                        acc.contact += pairsums::outer(t.phys->normalForce + ft, t.branch);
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
	d["kinetic"]    = pairsums::kineticStress(scene);
	d["capillary"]  = Matrix3r(cap / V);
	d["elastic"]    = Matrix3r(elastic / V);
	d["viscous"]    = Matrix3r(viscous / V);
	d["tangential"] = Matrix3r(tangential / V);
	d["nContacts"]  = nContacts;
	d["nDistant"]   = nDistant;
	d["nBridges"]   = r.nBridges;
	d["nReal"]      = nReal;
	d["volume"]     = V;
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
