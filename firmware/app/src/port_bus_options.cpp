// A port's bus specs from the command line (port_bus_options.hpp).
#include "latctl/app/port_bus_options.hpp"

#include <cstdint>

#include "latctl/config/toml_section.hpp"  // config::ConfigError

namespace latctl::app {

std::vector<std::string> port_bus_options(const std::vector<std::string>& given, const Port& port,
                                          const std::string& option) {
  const std::string name(port.port_name());
  std::vector<std::string> out(port.bus_count);
  for (const std::string& t : given) {
    const auto eq = t.find('=');
    const std::string head = eq == std::string::npos ? std::string() : t.substr(0, eq);
    if (head.empty() || head.find_first_of(":,") != std::string::npos) {  // a plain SPEC
      if (port.bus_count != 1) {
        throw config::ConfigError(option + " '" + t + "': the port '" + name + "' has " +
                                  std::to_string(port.bus_count) + " buses: give " + option + " NAME=SPEC for each");
      }
      if (given.size() != 1) {
        throw config::ConfigError(option + " '" + t + "': a plain SPEC must be the only " + option + " (the port '" +
                                  name + "' has one bus)");
      }
      out[0] = t;
      return out;
    }
    const std::uint8_t b = port.find_bus(head);
    if (b == Port::kNoIndex)
      throw config::ConfigError(option + " '" + t + "': '" + head + "' is not a bus of the port '" + name + "'");
    if (!out[b].empty()) throw config::ConfigError(option + " '" + t + "': the bus '" + head + "' is given twice");
    if (eq + 1 == t.size()) throw config::ConfigError(option + " '" + t + "': no spec after '='");
    out[b] = t.substr(eq + 1);
  }
  return out;
}

}  // namespace latctl::app
