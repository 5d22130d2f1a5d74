// Measurements of a sheared periodic scene: stress partitions and the velocity profile.
#pragma once

#include <lib/base/Math.hpp>
#include <lib/serialization/Serializable.hpp>

#include <boost/python/dict.hpp>
#include <boost/python/list.hpp>

namespace yade {

class ShearMeasurement : public Serializable {
public:
	boost::python::dict stressParts() const;
	boost::python::list velocityProfile(int nSlices) const;
	long                bridgeCount() const;
	// clang-format off
	YADE_CLASS_BASE_DOC_ATTRS_CTOR_PY(ShearMeasurement, Serializable,
		R"""(Measurements of the current (periodic) scene that a shear run records: the stress of Eq. 7 of Khamseh et al. (2015) split as Eq. 13 (contacts / distant bridges) and Eq. 14 (capillary / normal elastic / viscous / tangential) plus the kinetic part, and the velocity profile behind the recorded ``Delta``. It controls nothing (that is :yref:`SimpleShearServo`'s job) and holds no state: create one and call its methods, ``ShearMeasurement().stressParts()``.)""",
		/* no attributes */,
		/*ctor*/,
		.def("stressParts", &ShearMeasurement::stressParts,
		     "Dict of stress parts (tension positive, Matrix3) and counts, now. The parts, under the keys of ``StressParts.def`` (the only list of them): 'contact' and 'distant' (interactions with and without contact), 'kinetic', and by force: 'capillary', 'elastic', 'viscous', 'tangential' (for phys other than :yref:`CapillaryHertzPhys`, 'elastic' holds the whole normal force). Counts: 'nContacts', 'nDistant' (bridges between grains not in contact), 'nBridges' (all liquid bridges), 'nReal'; and 'volume'.")
		.def("bridgeCount", &ShearMeasurement::bridgeCount,
		     "Number of liquid bridges now (pairs of :yref:`CapillaryHertzPhys` with ``bridge``), without the stress sums: what the liquid-conserving variant rescales the volume by.")
		.def("velocityProfile", &ShearMeasurement::velocityProfile, (boost::python::arg("nSlices")),
		     "Mean fluctuation velocity v'_1 (mass weighted) in nSlices equal slices of the reduced coordinate x_2 in [0, 1) of the cell, grains binned by their centres (the velocity profile of the package's MODEL.md; the analysis package also has a volume-weighted one); NaN for an empty slice.")
	);
	// clang-format on
};
REGISTER_SERIALIZABLE(ShearMeasurement);

} // namespace yade
