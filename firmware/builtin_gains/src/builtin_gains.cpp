// Adapts the generated constexpr arrays to the GainTable interface; the data themselves live in the generated
// header so that a change of the default vehicle only regenerates and recompiles this one file.
#include "latctl/builtin_gains/builtin_gains.hpp"

#include "latctl/builtin_gains/table_data.hpp"

namespace latctl::builtin_gains {

namespace gen = generated;

static_assert(gen::kEntries >= 2 && gen::kEntries <= core::kGainTableCapacity,
              "the generated table does not fit core::GainTable");

const Info& info() noexcept {
  static constexpr Info kInfo{
      gen::kSourceFile,   gen::kVehicleName,  gen::kDiscretization, gen::kPeriod_s,  gen::kQ,      gen::kR,
      gen::kSpeedMin_mps, gen::kSpeedMax_mps, gen::kSpeedStep_mps,  gen::kInputHash, gen::kEntries};
  return kInfo;
}

core::GainTable::Status load(core::GainTable& table) noexcept {
  const core::GainTable::Status s = table.assign(gen::kSpeeds_mps, gen::kGains);
  if (s == core::GainTable::Status::kOk) table.set_identity(core::GainTableIdentity{gen::kInputHash, gen::kPeriod_s});
  return s;
}

}  // namespace latctl::builtin_gains
