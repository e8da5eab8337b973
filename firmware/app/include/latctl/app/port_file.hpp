// The port file: a car's CAN matrix as a configuration of the firmware (TOML, firmware/config/ports/). It names a
// DBC and maps every controller input onto its messages and signals; loading checks every mapped message and
// signal against the DBC and turns the file into the run-time app::Port. docs/ports.md describes every key.
//
//   [port]        name, dbc, buses, lanes, transmit
//   [rx.MESSAGE]  bus, checksum (none | latctl_crc8 | toyota), checksum_signal, counter, period_ms,
//                 timeout_periods, ranges = { SIGNAL = [min, max] }
//   [inputs.X]    X in speed_mps, yaw_rate_rad_s, swa_deg, swa_rate_deg_s, driver_torque_nm:
//                   signals = ["MESSAGE.SIGNAL", ...], combine (sum | mean), unit, scale, offset
//                 eps_state: signal, ready, active, fault;  engage: signal, on
//
// Start-up only: allocates and throws config::ConfigError, whose message names the port file, the key and the DBC
// item (and for a DBC syntax error the DBC file and line).
#pragma once

#include <string>
#include <vector>

#include "latctl/app/port.hpp"

namespace latctl::app {

struct LoadedPort {
  Port port;
  std::string path;                   // the port file
  std::string dbc_path;               // the DBC it was checked against, as found
  std::vector<std::string> warnings;  // the DBC parser's, "file:line: message"
};

// Where a port file's `dbc` is looked for: the port file's folder first, then each folder of the environment
// variable LATCTL_DBC_PATH (colon-separated), in order. An absolute `dbc` is taken as it is.
[[nodiscard]] LoadedPort load_port_file(const std::string& path);

}  // namespace latctl::app
