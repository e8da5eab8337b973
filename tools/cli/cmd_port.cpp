// `latctl port check PORT.toml`: loads a vehicle port file the way the firmware does (every mapped message and
// signal checked against its DBC) and prints what it resolved to: per message its bus, id, length, period, checksum,
// counter and timeout; per input the formula over the signals. Exit 0 when the port loads, 2 with the error (port
// file, key, DBC item) when it does not. A porting aid: what the firmware will read, before any car is on the bench.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "latctl/app/port_file.hpp"
#include "latctl/dbc/e2e.hpp"

namespace latctl::cli {

namespace {

const char* checksum_name(dbc::E2EProfile p) {
  switch (p) {
    case dbc::E2EProfile::kNone: return "none";
    case dbc::E2EProfile::kCrc8J1850Counter4: return "latctl_crc8";
    case dbc::E2EProfile::kToyotaSum: return "toyota";
  }
  return "?";
}

void print_set(const char* name, const app::PortValueSet& s) {
  std::printf(" %s [", name);
  for (std::size_t i = 0; i < s.count; ++i) std::printf("%s%lld", i ? ", " : "", static_cast<long long>(s.values[i]));
  std::printf("]");
}

int run_check(const std::string& path) {
  const app::LoadedPort loaded = app::load_port_file(path);
  for (const std::string& w : loaded.warnings) std::cerr << "latctl port: warning: " << w << "\n";
  const app::Port& p = loaded.port;
  const app::PortTx& tx = p.tx_message;
  const std::string sends = p.tx == app::PortTxKind::kNone ? "receive only"
                            : p.tx == app::PortTxKind::kLatctlAngle
                                ? "transmits latctl's STEERING_COMMAND"
                                : std::string("transmits ") + tx.message.name.data() +
                                      (p.tx == app::PortTxKind::kAngle ? " (angle)" : " (torque)");
  std::printf("port %s (%s), DBC %s\n", std::string(p.port_name()).c_str(), sends.c_str(), loaded.dbc_path.c_str());
  if (p.car_command()) {
    const dbc::MessageDesc& d = tx.message.desc;
    std::printf("tx %s,0x%03X,%u,%u ms,%s,%u,%u\n", tx.message.name.data(), static_cast<unsigned>(d.id),
                static_cast<unsigned>(d.length), tx.period_ms, checksum_name(d.e2e.profile),
                static_cast<unsigned>(d.e2e.checksum_byte),
                dbc::has_counter(d.e2e) ? static_cast<unsigned>(d.e2e.counter.length) : 0U);
    if (p.tx == app::PortTxKind::kAngle) {
      std::printf("tx limits: |angle| <= %.10g deg; per frame at", tx.max_angle_deg);
      for (std::size_t i = 0; i < tx.rate_points; ++i)
        std::printf("%s %.10g m/s up %.10g down %.10g", i ? "," : "", tx.rate_speeds_mps[i], tx.rate_up_deg[i],
                    tx.rate_down_deg[i]);
      std::printf("\n");
    } else {
      const auto& t = tx.torque;
      std::printf("tx limits: |torque| <= %.10g; per frame up %.10g down %.10g; within %.10g of the measured torque",
                  t.max, t.rate_up_per_frame, t.rate_down_per_frame, t.max_error_to_measured);
      if (tx.rt_max_delta > 0.0) {
        std::printf("; at most %.10g per %u ms (real time)", tx.rt_max_delta, static_cast<unsigned>(tx.rt_interval_ms));
      }
      std::printf("\n");
      std::printf("tx torque loop: kp %.10g /deg, ki %.10g /(deg s), kd %.10g s/deg, integral <= %.10g\n", t.kp_per_deg,
                  t.ki_per_deg_s, t.kd_per_deg_s, t.integral_max);
    }
  }
  std::printf("message,bus,id,length,period_ms,checksum,checksum_byte,counter_bits,timeout_periods,lane\n");
  for (std::size_t i = 0; i < p.message_count; ++i) {
    const app::PortMessage& m = p.messages[i];
    const bool counter = dbc::has_counter(m.desc.e2e);
    std::printf("%s,%s,0x%03X,%u,%u,%s,%s,%u,%s,%s\n", m.name.data(), p.bus_names[m.bus].data(),
                static_cast<unsigned>(m.desc.id), static_cast<unsigned>(m.desc.length), m.desc.cycle_time_ms,
                checksum_name(m.desc.e2e.profile),
                m.desc.e2e.profile == dbc::E2EProfile::kNone ? "-" : std::to_string(m.desc.e2e.checksum_byte).c_str(),
                counter ? static_cast<unsigned>(m.desc.e2e.counter.length) : 0U,
                m.timeout_periods == 0 ? "[rx]" : std::to_string(m.timeout_periods).c_str(),
                m.lane == app::LaneRole::kNone ? "-" : "mobileye");
  }
  for (std::size_t k = 0; k < app::kPortInputCount; ++k) {
    const auto input = static_cast<app::PortInput>(k);
    const app::PortScalar& s = p.input(input);
    std::printf("%s =", app::to_string(input));
    if (s.count == 0) {
      std::printf(" (not mapped: invalid)\n");
      continue;
    }
    if (input == app::PortInput::kEpsState || input == app::PortInput::kEngage) {
      std::printf(" %s.%s", p.messages[s.terms[0].message].name.data(), s.terms[0].signal_name.data());
      if (input == app::PortInput::kEpsState) {
        print_set("ready", p.eps_ready);
        print_set("active", p.eps_active);
        print_set("fault", p.eps_fault);
      } else {
        print_set("on", p.engage_on);
      }
      std::printf("\n");
      continue;
    }
    std::printf(" %.17g * (", s.scale);
    for (std::size_t t = 0; t < s.count; ++t) {
      std::printf("%s%.17g * %s.%s", t ? " + " : "", s.terms[t].weight, p.messages[s.terms[t].message].name.data(),
                  s.terms[t].signal_name.data());
    }
    std::printf(") + %.17g\n", s.offset);
  }
  return kExitOk;
}

}  // namespace

void add_port_command(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("port", "vehicle ports: check a port file against its DBC and print its mapping");
  cmd->require_subcommand(1);
  auto path = std::make_shared<std::string>();
  auto* check = cmd->add_subcommand("check", "load a port file as the firmware does and print what it resolved to");
  check->add_option("PORT", *path, "port file (TOML); its DBC is looked for beside it, then in LATCTL_DBC_PATH")
      ->required();
  check->callback([&ctx, path] { run_guarded(ctx, "port check", [&] { return run_check(*path); }); });
}

}  // namespace latctl::cli
