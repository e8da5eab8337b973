// Firmware configuration: loading, gain-table selection and the configured cycle.
#include "latctl/app/fw_config.hpp"

#include <filesystem>
#include <ostream>
#include <type_traits>

#include "latctl/app/port_file.hpp"
#include "latctl/config/controller_section.hpp"
#include "latctl/config/file_checks.hpp"
#include "latctl/config/param_reader.hpp"

namespace latctl::app {

namespace fs = std::filesystem;
using config::ConfigError;
using config::TomlSection;

namespace {

std::string resolve(const std::string& base_file, const std::string& p) {
  const fs::path path(p);
  if (path.is_absolute()) return path.lexically_normal().string();
  return (fs::path(base_file).parent_path() / path).lexically_normal().string();
}

TomlSection section_of(const std::string& file, const toml::table& root, const char* name) {
  const toml::node* node = root.get(name);
  if (node != nullptr && !node->is_table()) {
    throw ConfigError(file + ": " + name + ": expected a table [" + name + "]");
  }
  return TomlSection(file, name, node != nullptr ? node->as_table() : nullptr);
}

// Field access for the declared [rx], [rt] and [watchdog] keys (latctl/params/rx.def, rt.def, watchdog.def), in
// declaration order.
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc)                            \
  static_assert(std::is_same_v<decltype(FwCycleParams{}.field), type>, "rx.def: type of " #key); \
  static_assert(FwCycleParams{}.field == params::default_of<type>(params::kRx, #key), "default of " #key);
#include "latctl/params/rx.def"
#undef LATCTL_PARAM
constexpr params::Access<FwCycleParams> kRxAccess[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc)   \
  {[](const FwCycleParams& p) { return static_cast<double>(p.field); }, \
   [](FwCycleParams& p, double v) { p.field = params::from_si<type>(v); }},
#include "latctl/params/rx.def"
#undef LATCTL_PARAM
};
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc)                        \
  static_assert(std::is_same_v<decltype(RtOptions{}.field), type>, "rt.def: type of " #key); \
  static_assert(RtOptions{}.field == params::default_of<type>(params::kRt, #key), "default of " #key);
#include "latctl/params/rt.def"
#undef LATCTL_PARAM
constexpr params::Access<RtOptions> kRtAccess[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc) \
  {[](const RtOptions& o) { return static_cast<double>(o.field); },   \
   [](RtOptions& o, double v) { o.field = params::from_si<type>(v); }},
#include "latctl/params/rt.def"
#undef LATCTL_PARAM
};
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc)                                   \
  static_assert(std::is_same_v<decltype(WatchdogParams{}.field), type>, "watchdog.def: type of " #key); \
  static_assert(WatchdogParams{}.field == params::default_of<type>(params::kWatchdog, #key), "default of " #key);
#include "latctl/params/watchdog.def"
#undef LATCTL_PARAM
constexpr params::Access<WatchdogParams> kWatchdogAccess[] = {
#define LATCTL_PARAM(key, type, field, unit, to_si, def, lo, hi, doc)    \
  {[](const WatchdogParams& w) { return static_cast<double>(w.field); }, \
   [](WatchdogParams& w, double v) { w.field = params::from_si<type>(v); }},
#include "latctl/params/watchdog.def"
#undef LATCTL_PARAM
};

FwCycleParams parse_rx(const TomlSection& s) {
  FwCycleParams p;
  config::read_params<FwCycleParams>(s, params::kRx, kRxAccess, p);
  return p;
}

RtOptions parse_rt(const TomlSection& s) {
  RtOptions o;
  config::read_params<RtOptions>(s, params::kRt, kRtAccess, o);
  return o;
}

// [watchdog]: when the loop counts as healthy for the service watchdog (latctl/app/loop_health.hpp); the declared
// ranges are the ones LoopHealth::configure accepts.
WatchdogParams parse_watchdog(const TomlSection& s) {
  WatchdogParams w;
  config::read_params<WatchdogParams>(s, params::kWatchdog, kWatchdogAccess, w);
  return w;
}

// [controller] lives in the vehicle file or in the firmware file, never both (no silent merging of two sets).
void load_controller_section(FwConfig& cfg, const toml::table& fw_root) {
  const bool in_fw = fw_root.get("controller") != nullptr;
  const bool in_vehicle = cfg.vehicle.root.get("controller") != nullptr;
  if (in_fw && in_vehicle) {
    throw ConfigError(cfg.path + ": [controller] is given here and in the vehicle file " + cfg.vehicle_path +
                      "; keep one of them");
  }
  if (in_fw) {
    cfg.controller = config::parse_controller_section(section_of(cfg.path, fw_root, "controller"));
    cfg.controller_source = cfg.path;
  } else {
    // load_vehicle_file already read and validated it (defaults when absent).
    cfg.controller = cfg.vehicle.controller;
    cfg.controller_source = in_vehicle ? cfg.vehicle_path : "defaults (no [controller] section)";
  }
}

}  // namespace

FwConfig load_fw_config(const std::string& path) {
  FwConfig cfg;
  cfg.path = path;
  const toml::table root = config::parse_toml_file(path);
  config::check_top_level(path, root, {"firmware", "rx", "rt", "controller", "watchdog"});

  const TomlSection fw = section_of(path, root, "firmware");
  if (!fw.present()) throw ConfigError(path + ": missing section [firmware] (it names at least the vehicle file)");
  const std::string vehicle = fw.string("vehicle");
  if (vehicle.empty()) fw.fail_value("vehicle", "must name the vehicle TOML file");
  cfg.vehicle_path = resolve(path, vehicle);
  config::refuse_directory(path + ": [firmware] vehicle =", cfg.vehicle_path);
  if (const auto g = fw.optional_string("gain_table")) {
    if (g->empty()) fw.fail_value("gain_table", "must not be empty (leave the key out to use the built-in table)");
    cfg.gain_table_path = resolve(path, *g);
    config::refuse_directory(path + ": [firmware] gain_table =", *cfg.gain_table_path);
  }
  // A configured table is always required now (no fallback to other gains): the key that chose is gone.
  if (fw.has("gain_table_required")) {
    fw.fail_value("gain_table_required",
                  "no longer exists: a gain_table that is named must load and match the vehicle, or start-up stops "
                  "(there is no fallback to other gains); remove the key");
  }
  cfg.bus = fw.string_or("bus", "");
  if (const auto port = fw.optional_string("port")) {
    if (port->empty()) fw.fail_value("port", "must name a port file (leave the key out for latctl's own matrix)");
    cfg.port_path = resolve(path, *port);
    LoadedPort loaded = load_port_file(*cfg.port_path);
    cfg.port = std::make_shared<const Port>(loaded.port);
    cfg.port_warnings = std::move(loaded.warnings);
    cfg.port_dbc_path = loaded.dbc_path;
  }
  if (const toml::node* specs = fw.node("buses")) {
    if (!specs->is_table()) fw.fail_value("buses", "expected a table { BUS = \"SPEC\" }");
    if (!cfg.bus.empty())
      fw.fail_value("buses", "give bus (one bus) or buses (one spec per bus of the port), not both");
    const Port& port = cfg.port ? *cfg.port : latctl_port();
    cfg.buses.assign(port.bus_count, "");
    for (const auto& [key, node] : *specs->as_table()) {
      const std::uint8_t b = port.find_bus(key.str());
      if (b == Port::kNoIndex)
        fw.fail_value("buses",
                      "'" + std::string(key.str()) + "' is not a bus of the port " + std::string(port.port_name()));
      const auto* text = node.as_string();
      if (text == nullptr || text->get().empty()) fw.fail_value("buses", "expected a bus spec per bus");
      cfg.buses[b] = text->get();
    }
    for (std::size_t b = 0; b < port.bus_count; ++b) {
      if (cfg.buses[b].empty())
        fw.fail_value("buses", "no spec for the port's bus '" + std::string(port.bus_names[b].data()) + "'");
    }
  }
  if (const toml::node* ifs = fw.node("interfaces")) {
    if (!ifs->is_table()) fw.fail_value("interfaces", "expected a table { BUS = \"INTERFACE\" }");
    const Port& port = cfg.port ? *cfg.port : latctl_port();
    cfg.interfaces.assign(port.bus_count, "");
    for (const auto& [key, node] : *ifs->as_table()) {
      const std::uint8_t b = port.find_bus(key.str());
      if (b == Port::kNoIndex) {
        fw.fail_value("interfaces",
                      "'" + std::string(key.str()) + "' is not a bus of the port " + std::string(port.port_name()));
      }
      const auto* text = node.as_string();
      if (text == nullptr || text->get().empty()) fw.fail_value("interfaces", "expected an interface name per bus");
      cfg.interfaces[b] = text->get();
    }
    for (std::size_t b = 0; b < port.bus_count; ++b) {
      if (cfg.interfaces[b].empty()) {
        fw.fail_value("interfaces", "no interface for the port's bus '" + std::string(port.bus_names[b].data()) + "'");
      }
    }
  }
  fw.finish();

  cfg.cycle = parse_rx(section_of(path, root, "rx"));
  cfg.cycle.port = cfg.port.get();
  cfg.rt = parse_rt(section_of(path, root, "rt"));
  cfg.watchdog = parse_watchdog(section_of(path, root, "watchdog"));

  // The vehicle file is validated by its own loader; a problem there names that file.
  cfg.vehicle = config::load_vehicle_file(cfg.vehicle_path);
  load_controller_section(cfg, root);
  return cfg;
}

GainSelection select_gain_table(const FwConfig& cfg) {
  const LoopPeriod loop{cfg.controller.nominal_period_s,
                        "controller.nominal_period_s, [controller] from " + cfg.controller_source, &cfg.controller};
  return app::select_gain_table(cfg.vehicle, cfg.gain_table_path, loop, "[firmware] gain_table of " + cfg.path);
}

ConfiguredCycle build_cycle(const FwConfig& cfg) {
  ConfiguredCycle out;
  out.gains = select_gain_table(cfg);
  out.cycle = std::make_unique<FwCycle>();
  const FwConfigureResult r = out.cycle->configure(cfg.vehicle.vehicle, cfg.controller, *out.gains.table, cfg.cycle);
  if (!r.ok()) {
    throw ConfigError(cfg.path + ": the firmware refused the configuration (vehicle " + cfg.vehicle_path +
                      ", [controller] from " + cfg.controller_source + "): " + describe(r));
  }
  return out;
}

}  // namespace latctl::app
