// The interaction loop of this package's scenes without the generic dispatch.
#pragma once

#include <core/GlobalEngine.hpp>
#include <pkg/dem/Ig2_Sphere_Sphere_ScGeom.hpp>

#include "PendularCapillary.hpp"

namespace yade {

class PendularLoop : public GlobalEngine {
	// What the loop needs of a body for the distance check of a potential pair, by body id.
	struct SphereSlot {
		enum Kind : char { sphere, missing, shapeless, other } kind = missing;
		Vector3r position;
		Real     radius = 0;
	};
	std::vector<SphereSlot> spheres;
	void                    gatherSpheres();
	// Each thread's sums of the pairs' forces and torques, by body id, handed to the
	// ForceContainer once per body after the loop: its addForce writes shared words (its
	// synced flag and per-thread maxima side by side), which two threads calling it for
	// every pair keep pulling from each other's cache.
	struct ThreadSums {
		std::vector<Vector3r> force, torque;
		std::vector<char>     touched;
	};
	std::vector<ThreadSums> sums;
	void                    prepareSums(size_t bodies);
	void                    handOverSums();

public:
	void action() override;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS(PendularLoop, GlobalEngine,
		R"""(What :yref:`InteractionLoop` does with the functors ``[Ig2_Sphere_Sphere_ScGeom], [Ip2_FrictMat_FrictMat_CapillaryHertzPhys], [Law2_ScGeom_CapillaryHertzPhys_Pendular]``, for scenes of spheres only, calling the three functors directly (no dispatch matrix, no virtual calls) and checking the distance of potential pairs from positions and radii gathered once per step: the same :yref:`ScGeom` and :yref:`CapillaryHertzPhys` objects, the same order of operations per pair, the same OpenMP loop, each thread summing its pairs' forces per body in the order the generic loop adds them to the ForceContainer, the sums handed to it once per body after the loop: forces agree with the generic loop exactly on one thread and to rounding on more.

``yade_scripts.pendular.contact_engines`` builds it for the package's scenes (``loop='fast'``, the default), and the generic loop on request (``loop='generic'``) or for a scene that already holds a body that is not a sphere. Such a body added later, or a material the physics functor does not take, stops the step with an error naming it.)""",
		((shared_ptr<Ig2_Sphere_Sphere_ScGeom>,geomFunctor,new Ig2_Sphere_Sphere_ScGeom,,"Geometry functor (its ``interactionDetectionFactor`` applies)."))
		((shared_ptr<Ip2_FrictMat_FrictMat_CapillaryHertzPhys>,physFunctor,new Ip2_FrictMat_FrictMat_CapillaryHertzPhys,,"Physics functor (the liquid)."))
		((shared_ptr<Law2_ScGeom_CapillaryHertzPhys_Pendular>,lawFunctor,new Law2_ScGeom_CapillaryHertzPhys_Pendular,,"Contact law."))
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(PendularLoop);

} // namespace yade
