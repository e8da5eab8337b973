// Which bus spec goes to which of a port's buses, from a repeatable command-line option (`latctl-fw --bus`,
// `latctl plant --bus`). Start-up only: allocates and throws.
#pragma once

#include <string>
#include <vector>

#include "latctl/app/port.hpp"

namespace latctl::app {

// The bus spec of each of the port's buses from a repeatable command-line option: one SPEC for a port with one bus,
// or NAME=SPEC for each bus (NAME a bus of the port; a spec's own '=' follows a ':' or ','). By bus index; a bus not
// given is "". Throws config::ConfigError naming the option and the text: an unknown or repeated bus, no spec after
// '=', or a plain SPEC for a port with several buses.
[[nodiscard]] std::vector<std::string> port_bus_options(const std::vector<std::string>& given, const Port& port,
                                                        const std::string& option);

}  // namespace latctl::app
