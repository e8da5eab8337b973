// Bus spec parsing and the bus factory.
#include "latctl/hal/bus_factory.hpp"

#include <net/if.h>

#include "latctl/hal/candump_bus.hpp"
#include "latctl/hal/socketcan_bus.hpp"

namespace latctl::hal {
namespace {

constexpr const char* kForms =
    "expected socketcan:IFACE[,fd], candump:FILE[,interface=NAME], memory:NAME[,loopback] or null";

[[noreturn]] void bad(std::string_view spec, const std::string& why) {
  throw BusSpecError("bad bus spec '" + std::string(spec) + "': " + why + " (" + kForms + ")");
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t pos = s.find(sep, start);
    parts.push_back(s.substr(start, pos == std::string_view::npos ? std::string_view::npos : pos - start));
    if (pos == std::string_view::npos) return parts;
    start = pos + 1;
  }
}

}  // namespace

BusSpec parse_bus_spec(std::string_view spec) {
  BusSpec out;
  out.text = std::string(spec);
  if (spec.empty()) bad(spec, "empty");
  if (spec == "null") {
    out.kind = BusSpec::Kind::kNull;
    return out;
  }
  const std::size_t colon = spec.find(':');
  if (colon == std::string_view::npos) bad(spec, "no kind before ':'");
  const std::string_view kind = spec.substr(0, colon);
  const auto parts = split(spec.substr(colon + 1), ',');
  const std::string_view target = parts.front();
  if (target.empty()) bad(spec, "nothing after '" + std::string(kind) + ":'");
  out.target = std::string(target);

  if (kind == "socketcan") {
    out.kind = BusSpec::Kind::kSocketCan;
    if (target.size() >= IFNAMSIZ) bad(spec, "interface name longer than 15 characters");
    for (char c : target) {
      if (c == '/' || c == ' ' || c == '\t') bad(spec, "interface name contains '" + std::string(1, c) + "'");
      // It is printed in start-up reports and stats: a control character would reach the terminal.
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) bad(spec, "interface name contains a control character");
    }
  } else if (kind == "candump") {
    out.kind = BusSpec::Kind::kCandump;
  } else if (kind == "memory") {
    out.kind = BusSpec::Kind::kMemory;
  } else {
    bad(spec, "unknown kind '" + std::string(kind) + "'");
  }

  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string_view opt = parts[i];
    if (out.kind == BusSpec::Kind::kSocketCan && opt == "fd") {
      out.fd = true;
    } else if (out.kind == BusSpec::Kind::kCandump && opt.substr(0, 10) == "interface=" && opt.size() > 10) {
      out.interface_filter = std::string(opt.substr(10));
    } else if (out.kind == BusSpec::Kind::kMemory && opt == "loopback") {
      out.loopback = true;
    } else {
      bad(spec, "unknown option '" + std::string(opt) + "' for " + std::string(kind));
    }
  }
  return out;
}

MemoryBus& MemoryBusRegistry::bus(const std::string& name) {
  auto it = buses_.find(name);
  if (it == buses_.end()) it = buses_.emplace(name, std::make_unique<MemoryBus>(name, clock_)).first;
  return *it->second;
}

std::unique_ptr<CanBus> make_bus(const BusSpec& spec, const BusContext& context) {
  switch (spec.kind) {
    case BusSpec::Kind::kNull: return std::make_unique<NullBus>();
    case BusSpec::Kind::kSocketCan: {
      SocketCanOptions o;
      o.interface_name = spec.target;
      o.rx_ids = context.rx_ids;
      o.fd = spec.fd;
      o.clock = context.clock;
      return std::make_unique<SocketCanBus>(std::move(o));
    }
    case BusSpec::Kind::kCandump: {
      CandumpBusOptions o;
      o.path = spec.target;
      o.interface_filter = spec.interface_filter;
      o.clock = context.clock;
      return std::make_unique<CandumpBus>(std::move(o));
    }
    case BusSpec::Kind::kMemory: {
      if (context.memory == nullptr) {
        throw BusSpecError("bus spec '" + spec.text +
                           "': memory buses exist only inside one process (simulation); use socketcan: or candump:");
      }
      MemoryEndpointOptions o;
      o.loopback = spec.loopback;
      o.queue_capacity = context.memory_queue_capacity;
      return context.memory->bus(spec.target).connect(spec.target, o);
    }
  }
  throw BusSpecError("bus spec '" + spec.text + "': unknown kind");
}

}  // namespace latctl::hal
