#include "BridgeForceModels.hpp"

namespace yade {
namespace pendular {

	BridgeCoefs Soulie::prepare(const PairLiquid& p)
	{
		const Real  R2 = math::max(p.r1, p.r2);
		const Real  lv = math::log(p.volume / (R2 * R2 * R2));
		BridgeCoefs c;
		c.c0 = Mathr::PI * p.gamma * math::sqrt(p.r1 * p.r2);
		c.c1 = -1.1 * math::pow(p.volume / (R2 * R2 * R2), -0.53) / R2;
		c.c2 = -0.0082 * lv + 0.48;
		c.c3 = 0.0018 * lv + 0.078;
		return c;
	}

	template <class M> BridgeModel entry(const char* name, const char* doc) { return BridgeModel { name, doc, &M::prepare, &M::force, &M::contactSlope }; }

	const std::vector<BridgeModel>& bridgeModels()
	{
		static const std::vector<BridgeModel> models {
			BridgeModel { "none", "dry grains: no bridge, no capillary work", nullptr, nullptr, nullptr },
			entry<MaugisSphere>("maugis", "Maugis sphere-sphere form (Pitois et al. 2000; the Derjaguin small-bridge limit): 2V/(pi R h^2) = 4V/(pi a h^2) = V/(pi R* h^2)"),
			entry<MaugisPrinted>("maugis_printed", "Eq. 4 as printed in Khamseh et al. (2015): 2V/(pi a h^2), a the diameter"),
			entry<Soulie>("soulie", "parametrised formula of Soulie et al. (2006), zero contact angle"),
		};
		return models;
	}

	int bridgeModelIndex(const std::string& name)
	{
		const auto& m = bridgeModels();
		for (size_t i = 0; i < m.size(); ++i)
			if (m[i].name == name) return int(i);
		return -1;
	}

	std::string renamedBridgeModel(const std::string& name)
	{
		// Law version 2: the radius form became the default "maugis".
		return name == "maugis_radius" ? "maugis" : "";
	}

	std::string bridgeModelNames()
	{
		std::string s;
		for (const auto& m : bridgeModels())
			s += (s.empty() ? "" : ", ") + m.name;
		return s;
	}

} // namespace pendular
} // namespace yade
