#include "PendularCapillary.hpp"
#include "HertzMindlinForces.hpp"
#include "PendularPairLaw.hpp"

#include <core/Omega.hpp>
#include <core/Scene.hpp>

#include <sstream>

namespace yade {

YADE_PLUGIN((CapillaryHertzPhys)(Ip2_FrictMat_FrictMat_CapillaryHertzPhys)(Law2_ScGeom_CapillaryHertzPhys_Pendular));
CREATE_LOGGER(Ip2_FrictMat_FrictMat_CapillaryHertzPhys);
CREATE_LOGGER(Law2_ScGeom_CapillaryHertzPhys_Pendular);

namespace {
	void requireNonNegative(const char* name, Real value)
	{
		if (!(math::isfinite(value) && value >= 0)) {
			std::ostringstream s;
			s << name << " must be finite and >= 0, got " << value;
			throw std::invalid_argument(s.str());
		}
	}

	// Materials are checked when a pair is first created; the message names the parameter.
	std::string materialProblem(const FrictMat& m)
	{
		std::ostringstream s;
		if (!(math::isfinite(m.young) && m.young > 0)) s << "young must be finite and > 0, got " << m.young;
		else if (!(math::isfinite(m.poisson) && m.poisson > -1 && m.poisson <= 0.5))
			s << "poisson must lie in (-1, 0.5], got " << m.poisson;
		else if (!(math::isfinite(m.frictionAngle) && m.frictionAngle >= 0 && m.frictionAngle < Mathr::HALF_PI))
			s << "frictionAngle must be finite and in [0, pi/2), got " << m.frictionAngle;
		else if (!(math::isfinite(m.density) && m.density > 0))
			s << "density must be finite and > 0, got " << m.density;
		else
			return "";
		return "material '" + m.label + "' (id " + std::to_string(m.id) + "): " + s.str();
	}
} // namespace

/******************** Ip2_FrictMat_FrictMat_CapillaryHertzPhys *******/

void Ip2_FrictMat_FrictMat_CapillaryHertzPhys::validate()
{
	requireNonNegative("surfaceTension", surfaceTension);
	requireNonNegative("volume", volume);
	requireNonNegative("volumeRatio", volumeRatio);
	requireNonNegative("ruptureFactor (D0 / V^(1/3))", ruptureFactor);
	requireNonNegative("dampingRatio", dampingRatio);
	if (volume > 0 && volumeRatio > 0) throw std::invalid_argument("set either volume or volumeRatio, not both");
	const std::string renamed = pendular::renamedBridgeModel(forceModel);
	if (!renamed.empty()) {
		LOG_WARN("forceModel '" << forceModel << "' is now called '" << renamed << "' (law version 2: the radius form is the default); using '" << renamed << "'");
		forceModel = renamed;
	}
	const int idx = pendular::bridgeModelIndex(forceModel);
	if (idx < 0) throw std::invalid_argument("forceModel '" + forceModel + "' is unknown; choose one of: " + pendular::bridgeModelNames());
	modelIndex = idx;
}

std::string Ip2_FrictMat_FrictMat_CapillaryHertzPhys::materialProblemOf(const shared_ptr<Material>& m) const
{
	const auto* fm = dynamic_cast<const FrictMat*>(m.get());
	if (!fm) throw std::invalid_argument("materialProblem needs a FrictMat");
	return materialProblem(*fm);
}

Real Ip2_FrictMat_FrictMat_CapillaryHertzPhys::pairVolume(Real a) const { return volume > 0 ? volume : volumeRatio * a * a * a; }

bool Ip2_FrictMat_FrictMat_CapillaryHertzPhys::isWet() const { return modelIndex != 0 && surfaceTension > 0 && (volume > 0 || volumeRatio > 0); }

Real Ip2_FrictMat_FrictMat_CapillaryHertzPhys::detectionFactor(Real rMin) const
{
	if (!(rMin > 0)) throw std::invalid_argument("rMin must be > 0");
	if (hysteresis || !isWet()) return 1;
	// D0/(r1+r2): with an absolute volume largest for the smallest pair; with V/a^3 it is
	// ruptureFactor*cbrt(V/a^3)*a/(r1+r2), and a = 4 r1 r2/(r1+r2) <= r1+r2.
	if (volume > 0) return 1 + ruptureFactor * math::cbrt(volume) / (2 * rMin);
	return 1 + ruptureFactor * math::cbrt(volumeRatio);
}

Real Ip2_FrictMat_FrictMat_CapillaryHertzPhys::contactSlope(Real r1, Real r2) const
{
	if (!isWet()) return 0;
	const auto& m = pendular::bridgeModels()[modelIndex];
	return m.contactSlope(m.prepare({ r1, r2, surfaceTension, pairVolume(pendular::effectiveDiameter(r1, r2)) }));
}

void Ip2_FrictMat_FrictMat_CapillaryHertzPhys::go(const shared_ptr<Material>& m1, const shared_ptr<Material>& m2, const shared_ptr<Interaction>& I)
{
	if (I->phys) return;
	const auto* mat1 = YADE_CAST<FrictMat*>(m1.get());
	const auto* mat2 = YADE_CAST<FrictMat*>(m2.get());
	auto        p    = shared_ptr<CapillaryHertzPhys>(new CapillaryHertzPhys());
	I->phys          = p;
	// This runs inside InteractionLoop's OpenMP region, where an exception would abort
	// YADE: a bad material leaves the pair inert (all stiffnesses zero), names the
	// parameter in materialError and the log, and stops the run after this step.
	for (const auto* m : { mat1, mat2 }) {
		const std::string problem = materialProblem(*m);
		if (problem.empty()) continue;
#ifdef YADE_OPENMP
#pragma omp critical(pendularMaterialError)
#endif
		if (materialError.empty()) {
			materialError = problem;
			LOG_ERROR(problem << "; the run stops.");
		}
		scene->stopAtIter       = scene->iter + 1;
		p->tangensOfFrictionAngle = 0;
		return;
	}
	const auto* geom = YADE_CAST<ScGeom*>(I->geom.get());
	const Real  r1 = geom->radius1, r2 = geom->radius2;

	p->kno  = pendular::hertzPrefactor(mat1->young, mat1->poisson, mat2->young, mat2->poisson, r1, r2);
	p->kso  = pendular::mindlinPrefactor(mat1->young, mat1->poisson, mat2->young, mat2->poisson, r1, r2);
	p->tangensOfFrictionAngle = math::tan(math::min(mat1->frictionAngle, mat2->frictionAngle));
	p->dampingRatio           = dampingRatio;

	const Body* b1 = Body::byId(I->getId1(), scene).get();
	const Body* b2 = Body::byId(I->getId2(), scene).get();
	const Real  mA = b1->state->mass, mB = b2->state->mass;
	p->reducedMass = !b1->isDynamic() ? mB : (!b2->isDynamic() ? mA : mA * mB / (mA + mB));

	setLiquid(*p, r1, r2);
}

void Ip2_FrictMat_FrictMat_CapillaryHertzPhys::setLiquid(CapillaryHertzPhys& p, Real r1, Real r2) const
{
	p.hysteresis = hysteresis;
	p.forceModel = modelIndex;
	p.wet        = isWet();
	if (!p.wet) {
		p.bridge          = false;
		p.fCap            = 0;
		p.bridgeStart     = NaN;
		p.bridgeStartIter = -1;
		return;
	}
	const Real a = pendular::effectiveDiameter(r1, r2);
	p.volume     = pairVolume(a);
	p.D0         = ruptureFactor * math::cbrt(p.volume);
	p.F0         = pendular::tensileStrength(surfaceTension, a);
	const auto c = pendular::bridgeModels()[modelIndex].prepare({ r1, r2, surfaceTension, p.volume });
	p.bridgeCoefs = Vector3r(c.c0, c.c1, c.c2);
	p.bridgeCoef3 = c.c3;
}

void Ip2_FrictMat_FrictMat_CapillaryHertzPhys::updateLiquid(const shared_ptr<Interaction>& I) const
{
	auto* p    = I ? dynamic_cast<CapillaryHertzPhys*>(I->phys.get()) : nullptr;
	auto* geom = I ? dynamic_cast<ScGeom*>(I->geom.get()) : nullptr;
	if (!p || !geom) throw std::invalid_argument("updateLiquid needs an interaction with ScGeom and CapillaryHertzPhys");
	setLiquid(*p, geom->radius1, geom->radius2);
	pendular::notePairEdit();
}

long Ip2_FrictMat_FrictMat_CapillaryHertzPhys::updateLiquidAll() const
{
	const auto scene = Omega::instance().getScene();
	long       n     = 0;
	for (const auto& I : *scene->interactions) {
		if (!I->isReal()) continue;
		auto* p    = dynamic_cast<CapillaryHertzPhys*>(I->phys.get());
		auto* geom = dynamic_cast<ScGeom*>(I->geom.get());
		if (!p || !geom) continue;
		setLiquid(*p, geom->radius1, geom->radius2);
		++n;
	}
	pendular::notePairEdit();
	return n;
}

/******************** Law2_ScGeom_CapillaryHertzPhys_Pendular *******/

void Law2_ScGeom_CapillaryHertzPhys_Pendular::recordEnding(Body::id_t id1, Body::id_t id2, int kind, Real start, long startIter)
{
	if (!recordEndings) return;
	const Ending e { id1, id2, kind, start, scene->time, startIter, scene->iter };
#ifdef YADE_OPENMP
#pragma omp critical(pendularEndings)
#endif
	endings.push_back(e);
}

boost::python::list Law2_ScGeom_CapillaryHertzPhys_Pendular::takeEndings()
{
	boost::python::list out;
	for (const auto& e : endings)
		out.append(boost::python::make_tuple(e.id1, e.id2, e.kind == 0 ? "contact" : "bridge", e.start, e.end, e.startIter, e.endIter));
	endings.clear();
	return out;
}

bool Law2_ScGeom_CapillaryHertzPhys_Pendular::go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I)
{
	PairForces out;
	if (!pairForces(static_cast<ScGeom*>(ig.get()), static_cast<CapillaryHertzPhys*>(ip.get()), I, out)) return false;
	scene->forces.addForce(I->getId1(), out.force);
	scene->forces.addForce(I->getId2(), -out.force);
	if (out.torques) {
		scene->forces.addTorque(I->getId1(), out.torque1);
		scene->forces.addTorque(I->getId2(), out.torque2);
	}
	return true;
}

bool Law2_ScGeom_CapillaryHertzPhys_Pendular::pairForces(ScGeom* geom, CapillaryHertzPhys* p, const Interaction* I, PairForces& out)
{
	const auto relativeVelocity = [this, I]() {
		const State* s1 = Body::byId(I->getId1(), scene)->state.get();
		const State* s2 = Body::byId(I->getId2(), scene)->state.get();
		Vector3r     v  = s2->vel - s1->vel;
		if (scene->isPeriodic) v += scene->cell->intrShiftVel(I->cellDist);
		return v;
	};
	return pairLaw(*geom, *p, I->getId1(), I->getId2(), relativeVelocity, out);
}

} // namespace yade
