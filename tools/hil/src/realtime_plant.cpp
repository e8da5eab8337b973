// The HIL plant's real-time loop (see realtime_plant.hpp for the time and startup rules).
#include "latctl/hil/realtime_plant.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <optional>
#include <ostream>
#include <span>

#include "latctl/core/types.hpp"
#include "latctl/dbc/latctl_messages.hpp"
#include "latctl/hal/clock.hpp"
#include "latctl/hal/periodic_timer.hpp"
#include "latctl/plant/plant.hpp"
#include "latctl/sim/metrics.hpp"
#include "latctl/sim/port_vehicle.hpp"
#include "latctl/sim/trace.hpp"
#include "latctl/sim/trace_row.hpp"

namespace latctl::hil {

namespace {

namespace msg = dbc::latctl_if;

// CLOCK_REALTIME - CLOCK_MONOTONIC: SocketCAN stamps frames on the realtime clock, the loop runs on the monotonic one.
std::int64_t realtime_minus_monotonic() noexcept {
  const std::int64_t m1 = hal::monotonic_now_ns();
  const std::int64_t r = hal::realtime_now_ns();
  const std::int64_t m2 = hal::monotonic_now_ns();
  return r - (m1 + (m2 - m1) / 2);
}

struct Received {
  std::int64_t arrival_mono_ns = 0;
  hal::CanFrame frame;
};

// Frames the bus holds now, stamped on the monotonic clock (a frame without a kernel stamp counts as arriving now).
void drain(hal::CanBus& bus, std::vector<Received>& out) {
  std::array<hal::CanFrame, 64> batch{};
  const bool realtime = bus.timestamp_clock() == hal::TimestampClock::kRealtime;
  const std::int64_t offset = realtime ? realtime_minus_monotonic() : 0;
  for (;;) {
    const std::size_t n = bus.receive(std::span<hal::CanFrame>(batch.data(), batch.size()));
    const std::int64_t now = hal::monotonic_now_ns();
    for (std::size_t i = 0; i < n; ++i) {
      const std::int64_t stamp = batch[i].timestamp_ns;
      out.push_back({stamp > 0 ? stamp - offset : now, batch[i]});
    }
    if (n < batch.size()) break;
  }
}

bool stopping(const volatile std::sig_atomic_t* stop) { return stop != nullptr && *stop != 0; }

bool is_port_command(const app::Port& port, const hal::CanFrame& f) noexcept {
  const dbc::MessageDesc& d = port.tx_message.message.desc;
  return f.bus == 0 && f.id == d.id && f.extended == d.extended && !f.remote && !f.error;
}

}  // namespace

TimeDistribution distribution_us(std::vector<std::int64_t> samples_ns) {
  TimeDistribution d;
  d.count = samples_ns.size();
  if (samples_ns.empty()) return d;
  std::sort(samples_ns.begin(), samples_ns.end());
  auto rank = [&](double q) {  // nearest rank: the smallest value with at least ceil(q N) samples at or below it
    const auto r = static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples_ns.size())));
    return static_cast<double>(samples_ns[std::max<std::size_t>(r, 1) - 1]) * 1e-3;
  };
  d.p50_us = rank(0.50);
  d.p99_us = rank(0.99);
  d.max_us = static_cast<double>(samples_ns.back()) * 1e-3;
  return d;
}

std::vector<std::uint32_t> controller_frame_ids() { return {msg::SteeringCommand::kId, msg::LatctlStatus::kId}; }

RealtimePlantResult run_realtime_plant(const sim::SimSetup& setup, const plant::Scenario& scenario, hal::CanBus& bus,
                                       const RealtimePlantOptions& options, const volatile std::sig_atomic_t* stop,
                                       std::ostream& log) {
  const auto wall0 = std::chrono::steady_clock::now();
  RealtimePlantResult res;
  res.bus_spec = bus.name();
  sim::RunResult& run = res.run;
  RealtimePlantStats& st = res.stats;
  run.scenario = scenario.name;
  run.controller = sim::ControllerKind::kLqr;  // latctl-fw is the lqr controller
  run.seed = options.seed.value_or(scenario.seed);
  run.stress = scenario.stress;
  const std::int64_t period = std::llround(setup.controller.nominal_period_s * 1e9);
  const double period_s = static_cast<double>(period) * 1e-9;
  const double duration =
      options.duration_s > 0.0 ? std::min(options.duration_s, scenario.duration_s) : scenario.duration_s;
  std::vector<Received> pending;
  pending.reserve(1024);

  // ---- Startup: scenario time starts once the controller is known to be on the bus. ----
  const app::Port* port = setup.port.get();
  const bool torque_port = port != nullptr && port->tx == app::PortTxKind::kTorque;
  const std::string awaited = port != nullptr ? std::string(port->tx_message.message.name.data()) : "LATCTL_STATUS";
  const std::int64_t open_ns = hal::monotonic_now_ns();
  if (options.wait_controller_s > 0.0) {
    sim::EcuFrameDecoder probe;
    hal::PeriodicTimer poll(period);
    poll.start();
    bool seen = false;
    bool first_poll = true;
    log << "latctl plant: waiting up to " << options.wait_controller_s << " s for the controller's " << awaited
        << " on " << bus.name() << "\n"
        << std::flush;
    while (!seen) {
      pending.clear();
      drain(bus, pending);
      for (const Received& r : pending) {
        // On a car's bus the controller's sign of life is its command message (sent every period, requesting or
        // not); on latctl's own, LATCTL_STATUS.
        if (port != nullptr ? is_port_command(*port, r.frame)
                            : probe.decode(r.frame) == sim::EcuFrameDecoder::Kind::kStatus) {
          seen = true;
        }
      }
      st.frames_discarded_at_start += pending.size();
      if (seen) {
        st.controller_seen_before_start = first_poll;
        break;
      }
      first_poll = false;
      if (stopping(stop)) {
        st.stopped_early = true;
        res.controller_missing = true;
        return res;
      }
      if (static_cast<double>(hal::monotonic_now_ns() - open_ns) * 1e-9 > options.wait_controller_s) {
        res.controller_missing = true;
        st.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        return res;
      }
      (void)poll.wait();
    }
    st.controller_wait_s = static_cast<double>(hal::monotonic_now_ns() - open_ns) * 1e-9;
    log << "latctl plant: controller seen after " << st.controller_wait_s << " s; scenario " << scenario.name
        << " starts\n"
        << std::flush;
  }
  pending.clear();
  drain(bus, pending);  // whatever the controller said before t = 0 is not part of the run
  st.frames_discarded_at_start += pending.size();
  pending.clear();

  // ---- The run. ----
  plant::Plant plant(setup.vehicle, sim::plant_params_for(setup), scenario, run.seed);
  sim::VehicleFrameEncoder encoder;
  sim::EcuFrameDecoder decoder;
  std::optional<sim::PortVehicle> car;  // a car port: the vehicle side speaks that car's matrix
  if (port != nullptr) car.emplace(*port);
  std::vector<hal::CanFrame> frames;
  const auto ticks = static_cast<std::int64_t>(std::floor(duration / period_s + 1e-9)) + 1;  // rows of the SIL run
  run.trace.reserve(static_cast<std::size_t>(ticks));
  std::vector<std::int64_t> latency_ns, compute_ns, lateness_ns;
  latency_ns.reserve(static_cast<std::size_t>(ticks));
  compute_ns.reserve(static_cast<std::size_t>(ticks));
  lateness_ns.reserve(static_cast<std::size_t>(ticks) * 8);
  std::int64_t last_command_ns = -1;
  std::int64_t max_gap_ns = 0;
  const auto send = [&](const hal::CanFrame& f, std::int64_t publish_ns) {
    const hal::SendResult sr = bus.send(f);
    if (sr == hal::SendResult::kSent) {
      ++st.frames_sent;
    } else if (sr == hal::SendResult::kDropped) {
      ++st.frames_send_dropped;
    } else {
      ++st.frames_send_failed;
    }
    lateness_ns.push_back(hal::monotonic_now_ns() - publish_ns);
  };

  hal::PeriodicTimer timer(period);
  const std::int64_t t0 = hal::monotonic_now_ns() + period;
  timer.start(t0);
  st.start_monotonic_ns = t0;
  st.start_realtime_ns = t0 + realtime_minus_monotonic();
  std::int64_t next_tick = 0;
  while (next_tick < ticks) {
    if (stopping(stop)) break;
    const hal::Wake w = timer.wait();
    if (stopping(stop)) break;
    ++st.wakes;
    st.missed_deadlines += w.missed;
    latency_ns.push_back(w.latency_ns);
    drain(bus, pending);
    const std::int64_t due = std::min(ticks - 1, (w.deadline_ns - t0) / period);
    for (std::int64_t k = next_tick; k <= due; ++k) {
      if (k < due) ++st.late_ticks;
      const std::int64_t tick_ns = t0 + k * period;
      const double t = static_cast<double>(k) * period_s;
      // Controller frames up to this tick, in arrival order; each command acts from the instant it arrived.
      std::size_t used = 0;
      for (; used < pending.size() && pending[used].arrival_mono_ns <= tick_ns; ++used) {
        const Received& r = pending[used];
        if (car) {
          const std::uint64_t before = car->stats().commands;
          car->read(r.frame);
          if (car->stats().commands == before) continue;
        } else if (decoder.decode(r.frame) != sim::EcuFrameDecoder::Kind::kCommand) {
          continue;
        }
        const double ta = static_cast<double>(r.arrival_mono_ns - t0) * 1e-9;
        if (ta < plant.time_s() - 0.5 * plant.step_s()) ++st.commands_applied_late;
        plant.advance_to(ta);
        if (!car) {
          const sim::SteeringCommandRx& cmd = decoder.command();
          plant.command_steering(cmd.swa_cmd_deg * core::kRadPerDeg, cmd.request);
        } else if (torque_port) {
          plant.command_steering_torque(car->command().fraction, car->command().request);
        } else {
          plant.command_steering(car->command().value * core::kRadPerDeg, car->command().request);
        }
        ++st.commands_applied;
        if (st.first_command_s < 0.0) st.first_command_s = ta;
        if (last_command_ns >= 0) max_gap_ns = std::max(max_gap_ns, r.arrival_mono_ns - last_command_ns);
        last_command_ns = r.arrival_mono_ns;
      }
      pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(used));

      plant.advance_to(t);
      for (const plant::SensorMessage& m : plant.take_messages()) {
        frames.clear();
        const std::int64_t publish_rel_ns = std::llround(plant::publish_time_s(m) * 1e9);
        if (car) {
          // The car's messages go out at their own periods, each from the values published before it was due
          // (as in `latctl sim --port`); each frame is stamped with its due time.
          car->publish_due(publish_rel_ns - 1, frames);
          car->take(m, frames);
          for (const hal::CanFrame& f : frames) send(f, t0 + f.timestamp_ns);
        } else {
          encoder.encode(m, frames);
          for (const hal::CanFrame& f : frames) send(f, t0 + publish_rel_ns);
        }
      }
      if (car) {
        frames.clear();
        car->publish_due(tick_ns - t0, frames);
        for (const hal::CanFrame& f : frames) send(f, t0 + f.timestamp_ns);
      }
      sim::TraceRow row = sim::make_trace_row(t, plant.truth(), decoder, encoder);
      if (car) sim::fill_port_columns(*car, torque_port, row);
      sim::fill_jerk(run.trace.empty() ? nullptr : &run.trace.back(), row);
      run.trace.push_back(row);
    }
    next_tick = due + 1;
    compute_ns.push_back(hal::monotonic_now_ns() - w.wake_ns);
  }
  st.stopped_early = next_tick < ticks;
  st.ticks = run.trace.size();
  st.wake_latency = distribution_us(std::move(latency_ns));
  st.tick_compute = distribution_us(std::move(compute_ns));
  st.send_lateness = distribution_us(std::move(lateness_ns));
  st.frames_encoded = encoder.stats();
  st.controller_frames = decoder.stats();
  if (car) {
    st.frames_encoded = car->lane_stats();
    st.frames_encoded.frames = car->stats().frames;
    st.controller_frames.commands = car->stats().commands;
    st.controller_frames.bad_checksum = car->stats().bad_commands;
    st.controller_frames.counter_errors = car->stats().counter_errors;
    st.controller_frames.ignored = car->stats().ignored;
  }
  st.max_command_gap_ms = static_cast<double>(max_gap_ns) * 1e-6;
  run.summary =
      sim::summarize(run.trace, sim::metrics_spec_for(setup, scenario), sim::limit_model_for(setup, scenario));
  st.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace latctl::hil
