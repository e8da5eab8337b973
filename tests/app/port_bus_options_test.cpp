// port_bus_options: each spec of a repeatable --bus option goes to the port bus its NAME= names, and every other
// use is a ConfigError that names the option, the text and what is wrong with it.
#include "latctl/app/port_bus_options.hpp"

#include <gtest/gtest.h>

#include <array>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "latctl/config/toml_section.hpp"

namespace latctl::app {
namespace {

void set(std::array<char, kMaxPortName>& field, std::string_view text) {
  field.fill('\0');
  text.copy(field.data(), field.size() - 1);
}

Port port_with(std::initializer_list<std::string_view> buses) {
  EXPECT_LE(buses.size(), kMaxBuses);
  Port p;
  set(p.name, "two_bus_car");
  p.bus_count = 0;
  for (std::string_view b : buses) set(p.bus_names.at(p.bus_count++), b);
  return p;
}

std::string error_of(const std::vector<std::string>& given, const Port& port) {
  try {
    (void)port_bus_options(given, port, "--bus");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PortBusOptions, EachNamedSpecGoesToItsBusByIndexAndAMissingOneIsEmpty) {
  const Port p = port_with({"pt", "camera"});  // kMaxBuses: two
  // Given out of order; a spec may hold '=' itself after a ':' or ','.
  EXPECT_EQ(port_bus_options({"camera=socketcan:can1", "pt=candump:/tmp/a.log,speed=2"}, p, "--bus"),
            (std::vector<std::string>{"candump:/tmp/a.log,speed=2", "socketcan:can1"}));
  EXPECT_EQ(port_bus_options({"camera=vcan1"}, p, "--bus"), (std::vector<std::string>{"", "vcan1"}));
  EXPECT_EQ(port_bus_options({}, p, "--bus"), (std::vector<std::string>{"", ""}));
}

TEST(PortBusOptions, APlainSpecIsTheOneBusOfAOneBusPort) {
  const Port one = port_with({"pt"});
  EXPECT_EQ(port_bus_options({"vcan0"}, one, "--bus"), std::vector<std::string>{"vcan0"});
  // A ':' or ',' before the first '=' makes the whole text a spec, not NAME=SPEC.
  EXPECT_EQ(port_bus_options({"socketcan:vcan0=x"}, one, "--bus"), std::vector<std::string>{"socketcan:vcan0=x"});
  EXPECT_EQ(port_bus_options({"a,b=c"}, one, "--bus"), std::vector<std::string>{"a,b=c"});
  EXPECT_EQ(port_bus_options({"pt=vcan1"}, one, "--bus"), std::vector<std::string>{"vcan1"});
}

TEST(PortBusOptions, EveryMisuseNamesTheOptionTheTextAndTheFault) {
  const Port two = port_with({"pt", "camera"});
  EXPECT_EQ(error_of({"vcan0"}, two),
            "--bus 'vcan0': the port 'two_bus_car' has 2 buses: give --bus NAME=SPEC for each");
  EXPECT_EQ(error_of({"=vcan0"}, two),
            "--bus '=vcan0': the port 'two_bus_car' has 2 buses: give --bus NAME=SPEC for each");
  EXPECT_EQ(error_of({"radar=vcan2"}, two), "--bus 'radar=vcan2': 'radar' is not a bus of the port 'two_bus_car'");
  EXPECT_EQ(error_of({"pt=vcan0", "pt=vcan1"}, two), "--bus 'pt=vcan1': the bus 'pt' is given twice");
  EXPECT_EQ(error_of({"camera="}, two), "--bus 'camera=': no spec after '='");
  // A plain spec beside a named one, even on a one-bus port.
  const Port one = port_with({"pt"});
  EXPECT_EQ(error_of({"pt=vcan0", "vcan1"}, one),
            "--bus 'vcan1': a plain SPEC must be the only --bus (the port 'two_bus_car' has one bus)");
  EXPECT_EQ(error_of({"vcan1", "vcan2"}, one),
            "--bus 'vcan1': a plain SPEC must be the only --bus (the port 'two_bus_car' has one bus)");
  // The option's own name is the one given.
  try {
    (void)port_bus_options({"x=1"}, two, "--plant-bus");
    ADD_FAILURE() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "--plant-bus 'x=1': 'x' is not a bus of the port 'two_bus_car'");
  }
}

}  // namespace
}  // namespace latctl::app
