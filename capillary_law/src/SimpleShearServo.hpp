// Stress-controlled simple shear of a periodic cell, with the stress of Eq. 7 (contact + kinetic).
#pragma once

#include <core/GlobalEngine.hpp>
#include <lib/base/Math.hpp>


namespace yade {

struct ServoPairSums;

class SimpleShearServo : public GlobalEngine {
public:
	void action() override;
	// Stresses in YADE's convention (tension positive), cell volume from hSize.
	Matrix3r contactStress() const;
	Matrix3r kineticStress() const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(SimpleShearServo, GlobalEngine,
		R"""(Drive the periodic cell in simple shear, v_1 = ``shearRate`` x_2, and hold the compressive normal stress -sigma_22 at ``pressure`` by feedback on the velocity gradient's (1,1) component; L_1 and L_3 stay fixed. With ``isotropic`` the three diagonal components follow the mean pressure instead and there is no shear (preparation by compression).

Controlled stress: Eq. 7 of Khamseh et al. (2015), contact part sum f r / Omega over real interactions (:yref:`NormShearPhys` forces) plus the kinetic part sum m v' v' / Omega with v' the velocity fluctuation about the mean field ``velGrad*pos``. ``stress`` holds it in YADE's convention (tension positive); the target ``pressure`` and the error are compression positive.

Feedback law, with the relative error e = (-sigma_22 - pressure)/pressure (mean pressure when isotropic), updated every ``interval`` steps:

    target = G e   [ - compressionRate (1 - p/pressure) while p < pressure, isotropic only ]
    D_22  += beta (target - D_22),   clamped to |D_22| <= maxStrainRate

The cell is strained affinely (every grain's velocity follows the velocity gradient), so the contact network answers D_22 at once, elastically (d sigma_22/dt = ``stiffness`` D_22, stiffness = sum k_n (n_2 b_2)^2 / Omega over real pairs) and through the dashpots of :yref:`CapillaryHertzPhys` (sigma_22 = ``viscosity`` D_22, with c = 2 zeta sqrt(m* k_n) in place of k_n). Both are measured at each update (kept as slowly decaying envelopes) and cap the loop: G = min(``gain``, ``loopGain`` pressure/(stiffness dt interval)), so that one update changes the elastic stress by at most ``loopGain`` times the error; beta = min(``relaxation``, 0.5/(1 + G viscosity/pressure)), so the dashpots' answer cannot make the error change sign from one update to the next. With that lag the elastic loop (error -> D_22 -> stress) is a second-order recursion, stable for a loop gain g < (4 - 2 beta)/beta, i.e. g < 6 at beta = 0.5: the default ``loopGain`` 2 leaves a factor 3 for stiffness jumps the envelope has not seen yet. ``gain`` sets the slow, rheological response: a relative error relaxes within a strain of order shearRate/gain.

Energy: with ``O.trackEnergy = True`` the servo adds the cell's work on the grains each step, ``cellWork`` = -sum V sigma:L dt (tension-positive total stress with its kinetic part, the gradient that deformed the cell in the step; negative when energy goes in, YADE's sign for work from outside), so that it balances the law's potentials and dissipations and NewtonIntegrator's ``kinetic`` in ``O.energy.total()``.

Place the engine after :yref:`InteractionLoop` and before :yref:`NewtonIntegrator` (it sets :yref:`Cell.nextVelGrad`). It controls and measures only what it controls; the stress partitions and the velocity profile are :yref:`ShearMeasurement`'s.)""",
		((Real,shearRate,0,,"Shear rate gdot: velocity gradient component (0,1)."))
		((Real,pressure,0,,"Target compressive normal stress (> 0)."))
		((Real,gain,0,,"Largest strain rate D_22 per unit relative stress error (> 0); capped at each update (see above)."))
		((Real,relaxation,1,,"Largest fraction of the way D_22 moves to its target at each update, in (0, 1]; capped at each update."))
		((Real,loopGain,2,,"Elastic loop gain per update allowed by the cap on G, in (0, 4]: the stress change of one update over the error (see above)."))
		((Real,stiffness,0,Attr::readonly,"Affine elastic stiffness d(sigma_22)/d(strain_22) of the contact network: envelope of the values measured at the updates (see ``envelopeDecay``)."))
		((Real,viscosity,0,Attr::readonly,"Affine viscous coefficient sigma_22/D_22 of the dashpots: envelope as ``stiffness``."))
		((Real,envelopeDecay,1e-3,,"Relative decay per update of the ``stiffness`` and ``viscosity`` envelopes (a new larger value replaces them at once); slow, so that the caps do not follow the stress fluctuations."))
		((Real,maxStrainRate,0,,"Bound on |D_22| (> 0)."))
		((Real,compressionRate,0,,"Isotropic mode: strain rate of compression while the mean pressure is below ``pressure``."))
		((int,interval,1,,"Iterations between stress evaluations (and updates of D_22); >= 1."))
		((long,lastUpdate,-1000000000L,Attr::readonly,"Iteration of the last stress evaluation."))
		((bool,isotropic,false,,"Isotropic compression to ``pressure`` (no shear) instead of simple shear."))
		((Matrix3r,stress,Matrix3r::Zero(),Attr::readonly,"Total stress (contact + kinetic) of the last step, tension positive."))
		((Real,strainRate,0,Attr::readonly,"Last D_22 set (isotropic: each diagonal component)."))
		((Real,strain,0,,"Shear strain accumulated, integral of ``shearRate`` dt (set it when resuming)."))
		((Real,stressError,0,Attr::readonly,"Last relative error (-sigma_22 - pressure)/pressure (mean pressure when isotropic)."))
		((int,cellWorkIx,-1,(Attr::hidden|Attr::noSave),"Index of 'cellWork' in :yref:`O.energy<Scene.energy>`.")),
		/*ctor*/,
		.def("contactStress", &SimpleShearServo::contactStress, "Contact part of the stress, now (tension positive).")
		.def("kineticStress", &SimpleShearServo::kineticStress, "Kinetic part sum m v' v' / Omega, now.")
	);
	// clang-format on
	DECLARE_LOGGER;

private:
	void                 checkParameters() const;
	const ServoPairSums* loopSums() const;
};
REGISTER_SERIALIZABLE(SimpleShearServo);

} // namespace yade
