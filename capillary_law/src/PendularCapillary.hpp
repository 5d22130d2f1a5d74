// Hertz-Mindlin frictional contacts with pendular capillary bridges (Khamseh, Roux & Chevoir 2015).
#pragma once

#include <core/Dispatching.hpp>
#include <pkg/common/ElastMat.hpp>
#include <pkg/dem/FrictPhys.hpp>
#include <pkg/dem/ScGeom.hpp>

#include "BridgeForceModels.hpp"

namespace yade {

class CapillaryHertzPhys : public FrictPhys {
public:
	virtual ~CapillaryHertzPhys() = default;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR(CapillaryHertzPhys, FrictPhys,
		R"""(State of one pair for :yref:`Law2_ScGeom_CapillaryHertzPhys_Pendular`: a Hertz-Mindlin contact and a pendular liquid bridge.

Sign convention: scalar normal force parts are positive when repulsive; ``normalForce`` (inherited) is their sum times the unit normal, so YADE's stress utilities see the total force. ``shearForce`` is the tangential elastic force. Gap ``h = -penetrationDepth``; the pair is in contact when ``h <= 0``.

Times are :yref:`Scene.time` values (NaN when the state is absent); iterations are :yref:`Omega.iter` values (-1 when absent).)""",
		((Real,kno,0,Attr::readonly,"Hertz prefactor: elastic normal force ``kno*h^1.5`` for a deflection ``h``."))
		((Real,kso,0,Attr::readonly,"Mindlin prefactor: tangential stiffness ``kso*sqrt(h)``."))
		((Real,dampingRatio,0,Attr::readonly,"Normal viscous damping, fraction of the critical damping of the tangent normal stiffness."))
		((Real,reducedMass,0,Attr::readonly,"Reduced mass m1 m2/(m1+m2) of the pair (the dynamic body's mass against a fixed one)."))
		((Real,fElastic,0,Attr::readonly,"Hertz (elastic) normal force, >= 0."))
		((Real,fViscous,0,Attr::readonly,"Normal viscous force (positive resists approach); elastic + viscous is kept >= 0."))
		((Real,fCap,0,Attr::readonly,"Capillary force along the normal (negative = attractive)."))
		((bool,isContact,false,Attr::readonly,"True while the grains touch (h <= 0)."))
		((bool,isSliding,false,Attr::readonly,"True when the tangential force sits on the Coulomb limit."))
		((bool,bridge,false,Attr::readonly,"True while a liquid bridge joins the pair."))
		((bool,wet,false,Attr::readonly,"True when the pair can hold a bridge (force model not 'none', V > 0, surface tension > 0)."))
		((bool,hysteresis,true,Attr::readonly,"Bridges form only at contact (true) or as soon as h <= D0 (false)."))
		((int,forceModel,0,Attr::readonly,"Index of the bridge force model in the registry (see :yref:`Ip2_FrictMat_FrictMat_CapillaryHertzPhys.forceModel`)."))
		((Real,volume,0,Attr::readonly,"Bridge volume V."))
		((Real,D0,0,Attr::readonly,"Rupture distance: the bridge breaks when h > D0."))
		((Real,F0,0,Attr::readonly,"Tensile strength 4 pi Gamma R* = pi Gamma a, R* = R1 R2/(R1+R2) the Derjaguin radius (a/4 for equal spheres)."))
		((Vector3r,bridgeCoefs,Vector3r::Zero(),Attr::readonly,"Model coefficients c0, c1, c2 (see BridgeForceModels.hpp)."))
		((Real,bridgeCoef3,0,Attr::readonly,"Model coefficient c3."))
		((Real,contactStart,NaN,Attr::readonly,"Time at which the current contact began."))
		((long,contactStartIter,-1,Attr::readonly,"Iteration at which the current contact began."))
		((Real,bridgeStart,NaN,Attr::readonly,"Time at which the current bridge formed."))
		((long,bridgeStartIter,-1,Attr::readonly,"Iteration at which the current bridge formed."))
		((int,tableSlot,-1,(Attr::hidden|Attr::noSave),"Index of this pair's state in :yref:`PendularLoop`'s table (-1: none).")),
		createIndex();
	);
	// clang-format on
	pendular::BridgeCoefs coefs() const { return pendular::BridgeCoefs { bridgeCoefs[0], bridgeCoefs[1], bridgeCoefs[2], bridgeCoef3 }; }
	REGISTER_CLASS_INDEX(CapillaryHertzPhys, FrictPhys);
};
REGISTER_SERIALIZABLE(CapillaryHertzPhys);

class Ip2_FrictMat_FrictMat_CapillaryHertzPhys : public IPhysFunctor {
public:
	void go(const shared_ptr<Material>& b1, const shared_ptr<Material>& b2, const shared_ptr<Interaction>& interaction) override;
	// Throws std::invalid_argument (Python ValueError) naming the first bad parameter.
	void validate();
	void postLoad(Ip2_FrictMat_FrictMat_CapillaryHertzPhys&) { validate(); }
	Real contactSlope(Real r1, Real r2) const;
	FUNCTOR2D(FrictMat, FrictMat);
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(Ip2_FrictMat_FrictMat_CapillaryHertzPhys, IPhysFunctor,
		R"""(Create :yref:`CapillaryHertzPhys` from two :yref:`FrictMat` materials and the liquid parameters.

Elasticity: Hertz (Eq. 2 of Khamseh et al. 2015) from the materials' ``young`` and ``poisson``; tangential stiffness from Mindlin, so that ``K_T/K_N = (2-2nu)/(2-nu)`` for one material. Friction coefficient: tan of the smaller friction angle.

Liquid: one bridge of volume V per pair, formed at contact (or at h <= D0 when ``hysteresis`` is off) and broken when ``h > D0``. Either ``volume`` (absolute) or ``volumeRatio`` (V/a^3) is set, not both; ``a`` is the effective diameter ``4 R*`` = ``4 R1 R2/(R1+R2)`` (equal to the diameter for equal spheres; the Derjaguin generalisation for unequal ones), used in V/a^3 and, through R*, in F0 and in the gap term. D0 = ``ruptureFactor`` * V^(1/3), so the default 1 is the study's D0 = V^(1/3) and 0 breaks bridges at contact loss.

Force models (``forceModel``), ``R* = R1 R2/(R1+R2)`` the Derjaguin radius (a/4 for equal spheres of diameter a), F0 = 4 pi Gamma R* = pi Gamma a:

* ``maugis`` (default): the Maugis sphere-sphere law with the gap term 2V/(pi R h^2) = 4V/(pi a h^2) = V/(pi R* h^2) under the root, ``F = -F0 (1 - 1/sqrt(1 + V/(pi R* h^2)))``: the form of Maugis and of Pitois et al. (J. Colloid Interface Sci. 231, 26, 2000), the Derjaguin small-bridge limit of the toroidal approximation. It is the default because, measured with this package against the study's published values (N = 4000, I = 0.1, P* = 1), it gives mu* within 2% and Phi within 0.1% of them, where the printed form gives mu* 5% low (the package's ``MODEL.md``).
* ``maugis_printed``: Eq. 4 as printed in Khamseh et al. (2015), with the diameter: 2V/(pi a h^2) = V/(2 pi R* h^2), kept to show what the difference does.
* ``soulie``: the formula of Soulie et al. (2006) at zero contact angle.
* ``none``: dry grains.

``maugis_radius`` (law version 1's name of today's ``maugis``) is accepted with a warning and becomes ``maugis``. With ``none``, ``volume = volumeRatio = 0`` or ``surfaceTension = 0`` the pair is dry and costs nothing extra.

Detection range: with hysteresis a bridge only exists on a pair that touched, and YADE keeps real interactions whatever their bounds, so the default :yref:`Ig2_Sphere_Sphere_ScGeom` and :yref:`Bo1_Sphere_Aabb` suffice. Without hysteresis, set :yref:`Ig2_Sphere_Sphere_ScGeom.interactionDetectionFactor` and :yref:`Bo1_Sphere_Aabb.aabbEnlargeFactor` to ``detectionFactor(rMin)``.

Invalid parameters raise ValueError at construction or assignment. Invalid materials (young <= 0, poisson outside (-1, 0.5], friction angle NaN, negative or >= pi/2, density <= 0) are met inside the parallel interaction loop, where an exception would abort YADE: the pair is left inert, ``materialError`` names the parameter, the error is logged and the run stops after that step. ``yade_scripts.pendular.check_materials`` raises ValueError for them before a scene runs.)""",
		((Real,surfaceTension,0,Attr::triggerPostLoad,"Surface tension Gamma of the liquid, >= 0."))
		((Real,volume,0,Attr::triggerPostLoad,"Bridge volume V (absolute), >= 0; exclusive with ``volumeRatio``."))
		((Real,volumeRatio,0,Attr::triggerPostLoad,"Bridge volume in units of a^3 (V/a^3), >= 0; exclusive with ``volume``."))
		((Real,ruptureFactor,1,Attr::triggerPostLoad,"Rupture distance D0 in units of V^(1/3), >= 0 (default 1: D0 = V^(1/3))."))
		((bool,hysteresis,true,,"True: bridges form only at contact (the study's standard model). False: as soon as h <= D0."))
		((std::string,forceModel,pendular::defaultBridgeModel(),Attr::triggerPostLoad,"Bridge force model: maugis (default, the sphere-sphere radius form) | maugis_printed (Eq. 4 as printed in the study) | soulie | none; see the class description (the default is the registry's ``DEFAULT_MODEL``)."))
		((Real,dampingRatio,1.5,Attr::triggerPostLoad,"Normal viscous damping ratio zeta, >= 0 (c_n = 2 zeta sqrt(m* K_N)). For Hertz contacts the restitution coefficient then does not depend on the impact velocity: e = 0.27, 0.12, 0.066, 0.041 for zeta = 0.5, 1, 1.5, 2; the default 1.5 gives the near-zero restitution of the study."))
		((std::string,materialError,"",Attr::readonly,"First invalid material met while creating pairs (empty if none). Such pairs carry no force and the run stops after the step.")),
		/*ctor*/,
		/*py*/
		.def("detectionFactor", &Ip2_FrictMat_FrictMat_CapillaryHertzPhys::detectionFactor, (boost::python::arg("rMin")),
		     "Interaction detection factor (distance / (r1+r2)) reaching D0 for every pair of spheres of radius >= rMin: 1 with hysteresis or when dry (real interactions persist), else 1 + max D0/(r1+r2).")
		.def("contactSlope", &Ip2_FrictMat_FrictMat_CapillaryHertzPhys::contactSlope, (boost::python::arg("r1"), boost::python::arg("r2")),
		     "|dF_cap/dh| at contact for a pair of radii r1, r2 (0 when dry): the capillary stiffness the time-step rule must resolve.")
		.def("materialProblem", &Ip2_FrictMat_FrictMat_CapillaryHertzPhys::materialProblemOf, (boost::python::arg("material")),
		     "What is wrong with a FrictMat for this law (the rule pairs are checked with), or '' when nothing is: young > 0, poisson in (-1, 0.5], frictionAngle in [0, pi/2), density > 0, all finite.")
		.def("updateLiquid", &Ip2_FrictMat_FrictMat_CapillaryHertzPhys::updateLiquid, (boost::python::arg("interaction")),
		     "Give an existing pair this functor's current liquid (wet or dry, V, D0, F0, force model, hysteresis), keeping its contact state, tangential force and ages: how a run changes P* (surfaceTension) or V mid-way. A bridge that the new D0 no longer reaches breaks at the next step; drying removes it without recording an ending.")
		.def("updateLiquidAll", &Ip2_FrictMat_FrictMat_CapillaryHertzPhys::updateLiquidAll,
		     "``updateLiquid`` for every real pair of the current scene with :yref:`ScGeom` and :yref:`CapillaryHertzPhys` (in C++, for large scenes); returns how many were updated.")
	);
	// clang-format on
	Real detectionFactor(Real rMin) const;
	std::string materialProblemOf(const shared_ptr<Material>& m) const;
	bool isWet() const;
	void updateLiquid(const shared_ptr<Interaction>& I) const;
	long updateLiquidAll() const;
	// Bridge volume of a pair of effective diameter a: `volume`, or `volumeRatio` a^3.
	Real pairVolume(Real a) const;
	int  modelIndex = pendular::bridgeModelIndex(pendular::defaultBridgeModel());
	DECLARE_LOGGER;

private:
	// The liquid fields of a pair of radii r1, r2 from the current parameters.
	void setLiquid(CapillaryHertzPhys& p, Real r1, Real r2) const;
};
REGISTER_SERIALIZABLE(Ip2_FrictMat_FrictMat_CapillaryHertzPhys);

class Law2_ScGeom_CapillaryHertzPhys_Pendular : public LawFunctor {
public:
	// What one pair exerts: force on body 1 (body 2 gets -force) and, in contact, the torques.
	struct PairForces {
		Vector3r force, torque1, torque2;
		bool     torques = false;
	};
	// The law for one pair: updates its phys (energies and endings too) and fills out; false
	// when neither contact nor bridge remains (the pair is then to be erased).
	bool pairForces(ScGeom* geom, CapillaryHertzPhys* p, const Interaction* I, PairForces& out);
	// The same law on any geometry and pair state with the fields it uses (PendularPairLaw.hpp):
	// PendularLoop's table runs it on flat arrays.
	template <class G, class P, class V> bool pairLaw(const G& geom, P& p, Body::id_t id1, Body::id_t id2, V&& relativeVelocity, PairForces& out);
	bool go(shared_ptr<IGeom>& ig, shared_ptr<IPhys>& ip, Interaction* I) override;
	boost::python::list takeEndings();
	FUNCTOR2D(ScGeom, CapillaryHertzPhys);
	// A contact or bridge that ended: kind 0 = contact, 1 = bridge.
	struct Ending {
		Body::id_t id1, id2;
		int        kind;
		Real       start, end;
		long       startIter, endIter;
	};
	std::vector<Ending> endings;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(Law2_ScGeom_CapillaryHertzPhys_Pendular, LawFunctor,
		R"""(Hertz-Mindlin contact with Coulomb friction, normal viscous damping and a pendular capillary bridge, for spheres (Khamseh, Roux & Chevoir, PRE 92, 022201, 2015).

Per step and pair, with gap ``h = -penetrationDepth``:

* contact (``h <= 0``): Hertz force ``kno*|h|^1.5``; tangential force incremental with stiffness ``kso*sqrt(|h|)``, carried with the contact frame (rotation and twist) and scaled by the stiffness ratio when the stiffness drops (Agnolin & Roux 2007), limited by ``mu`` times the elastic normal force (the capillary attraction is not subtracted); normal viscous force ``2 zeta sqrt(m* K_N)`` times the approach velocity, with elastic + viscous kept >= 0;
* bridge: formed at contact (or at ``h <= D0`` without hysteresis), broken when ``h > D0``; force ``-F0`` at contact and the model's law for ``0 < h <= D0``;
* the interaction is erased when neither contact nor bridge remains.

Forces act along the line of centres (normal) and in the tangent plane at the contact point; spheres only.

Energy (with ``O.trackEnergy = True``, YADE's :yref:`O.energy<Scene.energy>` conventions: potentials are reset each step, dissipations accumulate), so that with NewtonIntegrator's ``kinetic`` and :yref:`SimpleShearServo`'s ``cellWork`` the sum ``O.energy.total()`` stays constant up to the integration error:

* ``elastPotential``: Hertz ``2/5 kno h^2.5`` plus the tangential spring's ``|F_T|^2 / (2 K_T)``;
* ``capPotential``: each bridge's integral of its force from h to D0 (<= 0), continued linearly in overlap (where the force keeps its contact value);
* ``plastDissip``: work against Coulomb friction, the limit force times the plastic slip (sliding);
* ``viscDissip``: work of the normal viscous force;
* ``tangStiffDissip``: spring energy lost to stiffness changes (the Agnolin-Roux rescaling, a stiffer spring at the same force) and released when a contact opens with a tangential force;
* ``capFormation``: the surface energy a bridge releases when it forms (minus its potential then): the capillary hysteresis.)""",
		((bool,recordEndings,false,,"Record every contact and bridge ending (pair, kind, start and end time and iteration) for :yref:`takeEndings<Law2_ScGeom_CapillaryHertzPhys_Pendular.takeEndings>`. Off by default: a run that does not study ages pays nothing."))
		((int,plastDissipIx,-1,(Attr::hidden|Attr::noSave),"Index of 'plastDissip' in :yref:`O.energy<Scene.energy>`."))
		((int,viscDissipIx,-1,(Attr::hidden|Attr::noSave),"Index of 'viscDissip'."))
		((int,elastPotentialIx,-1,(Attr::hidden|Attr::noSave),"Index of 'elastPotential'."))
		((int,tangStiffDissipIx,-1,(Attr::hidden|Attr::noSave),"Index of 'tangStiffDissip'."))
		((int,capPotentialIx,-1,(Attr::hidden|Attr::noSave),"Index of 'capPotential'."))
		((int,capFormationIx,-1,(Attr::hidden|Attr::noSave),"Index of 'capFormation'.")),
		/*ctor*/,
		/*py*/
		.def("takeEndings", &Law2_ScGeom_CapillaryHertzPhys_Pendular::takeEndings,
		     "Return the recorded endings as a list of tuples (id1, id2, kind, start, end, startIter, endIter), kind 'contact' or 'bridge', and clear them.")
		.add_property("nEndings", &Law2_ScGeom_CapillaryHertzPhys_Pendular::nEndings, "Number of endings recorded and not yet taken.")
	);
	// clang-format on
	size_t nEndings() const { return endings.size(); }
	DECLARE_LOGGER;

private:
	void recordEnding(Body::id_t id1, Body::id_t id2, int kind, Real start, long startIter);
};
REGISTER_SERIALIZABLE(Law2_ScGeom_CapillaryHertzPhys_Pendular);

} // namespace yade
