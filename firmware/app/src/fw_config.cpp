// Firmware configuration: loading, gain-table selection and the configured cycle.
#include "latctl/app/fw_config.hpp"

#include <filesystem>

#include "latctl/config/controller_section.hpp"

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

std::uint32_t periods(const TomlSection& s, const char* key, std::uint32_t fallback) {
  const std::int64_t v = s.integer_or(key, fallback);
  if (v < 1 || v > 1000) s.fail_value(key, "must be an integer in 1..1000 (periods of the message's cycle time)");
  return static_cast<std::uint32_t>(v);
}

FwCycleParams parse_rx(const TomlSection& s) {
  FwCycleParams p;
  p.timeouts.vehicle_dynamics_periods =
      periods(s, "vehicle_dynamics_timeout_periods", p.timeouts.vehicle_dynamics_periods);
  p.timeouts.eps_status_periods = periods(s, "eps_status_timeout_periods", p.timeouts.eps_status_periods);
  p.timeouts.lka_request_periods = periods(s, "lka_request_timeout_periods", p.timeouts.lka_request_periods);
  p.timeouts.lane_periods = periods(s, "lane_timeout_periods", p.timeouts.lane_periods);
  const double window_s = s.positive_or("lane_pair_window_s", static_cast<double>(p.store.lane_pair_window_ns) * 1e-9);
  if (window_s > 1.0) s.fail_value("lane_pair_window_s", "must be at most 1 s");
  p.store.lane_pair_window_ns = static_cast<std::int64_t>(window_s * 1e9 + 0.5);
  const std::int64_t weight = s.integer_or("e2e_error_weight", p.e2e.e2e_error_weight);
  if (weight < 1 || weight > 1000) s.fail_value("e2e_error_weight", "must be an integer in 1..1000");
  p.e2e.e2e_error_weight = static_cast<std::uint32_t>(weight);
  const std::int64_t threshold = s.integer_or("e2e_threshold", p.e2e.e2e_threshold);
  if (threshold < 1 || threshold > 100000) s.fail_value("e2e_threshold", "must be an integer in 1..100000");
  p.e2e.e2e_threshold = static_cast<std::uint32_t>(threshold);
  const std::int64_t frames = s.integer_or("max_frames_per_cycle", static_cast<std::int64_t>(p.max_rx_frames_per_cycle));
  if (frames < 1 || frames > 100000) s.fail_value("max_frames_per_cycle", "must be an integer in 1..100000");
  p.max_rx_frames_per_cycle = static_cast<std::size_t>(frames);
  s.finish();
  return p;
}

RtOptions parse_rt(const TomlSection& s) {
  RtOptions o;
  const std::int64_t prio = s.integer_or("priority", o.priority);
  if (prio < 0 || prio > 99) s.fail_value("priority", "must be 0 (no real-time scheduling) or a SCHED_FIFO priority 1..99");
  o.priority = static_cast<int>(prio);
  const std::int64_t cpu = s.integer_or("cpu", o.cpu);
  if (cpu < -1 || cpu > 4095) s.fail_value("cpu", "must be -1 (no pinning) or a CPU number 0..4095");
  o.cpu = static_cast<int>(cpu);
  o.lock_memory = s.boolean_or("lock_memory", o.lock_memory);
  const std::int64_t slack = s.integer_or("timer_slack_ns", o.timer_slack_ns);
  if (slack < 0 || slack > 1'000'000'000) s.fail_value("timer_slack_ns", "must be 0 (leave the default) or 1..1e9 ns");
  o.timer_slack_ns = slack;
  s.finish();
  return o;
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
  config::check_top_level(path, root, {"firmware", "rx", "rt", "controller"});

  const TomlSection fw = section_of(path, root, "firmware");
  if (!fw.present()) throw ConfigError(path + ": missing section [firmware] (it names at least the vehicle file)");
  const std::string vehicle = fw.string("vehicle");
  if (vehicle.empty()) fw.fail_value("vehicle", "must name the vehicle TOML file");
  cfg.vehicle_path = resolve(path, vehicle);
  if (const auto g = fw.optional_string("gain_table")) {
    if (g->empty()) fw.fail_value("gain_table", "must not be empty (leave the key out to use the built-in table)");
    cfg.gain_table_path = resolve(path, *g);
  }
  // A configured table is always required now (no fallback to other gains): the key that chose is gone.
  if (fw.has("gain_table_required")) {
    fw.fail_value("gain_table_required",
                  "no longer exists: a gain_table that is named must load and match the vehicle, or start-up stops "
                  "(there is no fallback to other gains); remove the key");
  }
  cfg.bus = fw.string_or("bus", "");
  fw.finish();

  cfg.cycle = parse_rx(section_of(path, root, "rx"));
  cfg.rt = parse_rt(section_of(path, root, "rt"));

  // The vehicle file is validated by its own loader; a problem there names that file.
  cfg.vehicle = config::load_vehicle_file(cfg.vehicle_path);
  load_controller_section(cfg, root);
  return cfg;
}

GainSelection select_gain_table(const FwConfig& cfg) {
  const LoopPeriod loop{cfg.controller.nominal_period_s, "controller.nominal_period_s, [controller] from " +
                                                             cfg.controller_source};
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
