#include "BridgeForceModels.hpp"

#include <atomic>
#include <stdexcept>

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

	template <class M> BridgeModel entry(const char* name, const char* doc) { return BridgeModel { name, doc, &M::prepare, &M::force, &M::contactSlope, &M::potential }; }

	const std::vector<BridgeModel>& bridgeModels()
	{
#define BRIDGE_MODEL(name, M, doc) entry<M>(#name, doc),
#define RENAMED_MODEL(old, now)
#define DEFAULT_MODEL(name)
		static const std::vector<BridgeModel> models {
#include "BridgeModelRegistry.def"
		};
#undef BRIDGE_MODEL
#undef RENAMED_MODEL
#undef DEFAULT_MODEL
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
#define BRIDGE_MODEL(name, M, doc)
#define RENAMED_MODEL(old, now) \
	if (name == #old) return #now;
#define DEFAULT_MODEL(name)
#include "BridgeModelRegistry.def"
#undef BRIDGE_MODEL
#undef RENAMED_MODEL
#undef DEFAULT_MODEL
		return "";
	}

	std::string defaultBridgeModel()
	{
#define BRIDGE_MODEL(name, M, doc)
#define RENAMED_MODEL(old, now)
#define DEFAULT_MODEL(name) return #name;
#include "BridgeModelRegistry.def"
#undef BRIDGE_MODEL
#undef RENAMED_MODEL
#undef DEFAULT_MODEL
		throw std::logic_error("BridgeModelRegistry.def names no DEFAULT_MODEL");
	}

	namespace {
		std::atomic<long> edits { 0 }, syncPoints { 0 };
	}
	long pairEdits() { return edits.load(); }
	void notePairEdit() { ++edits; }
	long syncEpoch() { return syncPoints.load(); }
	void noteSyncPoint() { ++syncPoints; }

	std::string bridgeModelNames()
	{
		std::string s;
		for (const auto& m : bridgeModels())
			s += (s.empty() ? "" : ", ") + m.name;
		return s;
	}

} // namespace pendular
} // namespace yade
