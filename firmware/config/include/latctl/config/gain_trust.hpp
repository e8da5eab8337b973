// The firmware's start-up check of the gains it is given (core/gain_check.hpp) as the front ends report it: every
// front end that runs the controller (latctl-fw, `latctl replay`, `latctl sim`, `latctl plant --gain-table`) and
// `latctl gaingen` itself (so it never writes a table the firmware would refuse) call it with the vehicle file
// and the [controller] they run with. Start-up only: allocates and throws.
#pragma once

#include <string>

#include "latctl/config/vehicle_file.hpp"
#include "latctl/core/controller_params.hpp"
#include "latctl/core/gain_check.hpp"
#include "latctl/core/gain_table.hpp"

namespace latctl::config {

// What failed, where, and the value against its bound ("at 10 m/s: the closed loop is not stable ...: spectral
// radius 1.085 > 0.99967").
[[nodiscard]] std::string describe(const core::GainCheckResult& result);

// Throws ConfigError "TABLE: gains refused for the vehicle of FILE: <describe>. Make a table ... with: COMMAND" unless
// the table passes core::check_gain_table for this vehicle, the controller's engage speed range and the period.
// remake_command may be empty (no hint).
void check_gain_trust(const core::GainTable& table, const std::string& table_name, const VehicleFile& vehicle,
                      const core::ControllerParams& controller, double period_s, const std::string& remake_command);

}  // namespace latctl::config
