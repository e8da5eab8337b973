// The start-up check of a gain table against the vehicle model, as a ConfigError naming table, file, speed and check.
#include "latctl/config/gain_trust.hpp"

#include <cstdio>

#include "latctl/config/toml_section.hpp"

namespace latctl::config {

namespace {

std::string number(double v) {
  char buf[40];
  (void)std::snprintf(buf, sizeof buf, "%.8g", v);
  return buf;
}

}  // namespace

std::string describe(const core::GainCheckResult& r) {
  std::string what;
  switch (r.status) {
    case core::GainCheck::kGridLow:
      what = "the grid starts at " + number(r.value) + " m/s, above engage_speed_min_mps = " + number(r.limit) + " m/s";
      break;
    case core::GainCheck::kGridHigh:
      what = "the grid ends at " + number(r.value) + " m/s, below speed_max_mps = " + number(r.limit) + " m/s";
      break;
    case core::GainCheck::kSpeedTooLow:
      what = "grid speed " + number(r.value) + " m/s is below " + number(r.limit) + " m/s, where the model is singular";
      break;
    case core::GainCheck::kNonFinite:
    case core::GainCheck::kOutOfBounds:
      what = "at " + number(r.speed_mps) + " m/s: " + core::to_string(r.status);
      if (r.gain_index >= 0) {
        what += ": " + std::string(core::gain_name(r.gain_index)) + " = " + number(r.value);
        if (r.status == core::GainCheck::kOutOfBounds) what += ", bound " + number(r.limit);
      }
      break;
    case core::GainCheck::kWrongSign:
      what = "at " + number(r.speed_mps) + " m/s: " + core::to_string(r.status) + ": " + core::gain_name(r.gain_index) +
             " = " + number(r.value) + ", the model requires it " + (r.limit > 0.0 ? "> 0" : "< 0");
      break;
    case core::GainCheck::kUnstable:
      what = "at " + number(r.speed_mps) + " m/s: " + core::to_string(r.status) + ": spectral radius " +
             number(r.value) + " > " + number(r.limit);
      break;
    case core::GainCheck::kOk:
    case core::GainCheck::kNoTable:
    case core::GainCheck::kBadSetup: what = core::to_string(r.status); break;
  }
  return what;
}

void check_gain_trust(const core::GainTable& table, const std::string& table_name, const VehicleFile& vehicle,
                      const core::ControllerParams& controller, double period_s, const std::string& remake_command) {
  const core::GainCheckResult r = core::check_gain_table(table, vehicle.vehicle, period_s,
                                                         controller.engage_speed_min_mps, controller.speed_max_mps);
  if (r.ok()) return;
  const std::string hint =
      remake_command.empty() ? std::string() : ". Make a table for this vehicle with: " + remake_command;
  throw ConfigError(table_name + ": gains refused for the vehicle of " + vehicle.path + ": " + describe(r) + hint);
}

}  // namespace latctl::config
