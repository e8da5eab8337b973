// A scripted car for the cycle tests: one endpoint on the in-memory bus that sends what the vehicle, EPS, body
// switch and camera would (hand-built frames, each at its DBC rate, counters stepping), and collects what the
// firmware sends back. The EPS "follows" the last requested angle exactly, so the measured angle is the command.
#pragma once

#include <memory>
#include <vector>

#include "hand_frames.hpp"
#include "latctl/hal/clock.hpp"
#include "latctl/hal/memory_bus.hpp"

namespace latctl::apptest {

struct CarState {
  double speed_mps = 20.0;
  double yaw_rate_rad_s = 0.0;
  std::uint8_t eps_state = 1;  // ready
  double driver_torque_nm = 0.0;
  bool lka_switch = true;
  // ISO 8855 lane lines (y left): the car sends them in Mobileye sign.
  double left_c0_m = 1.8;
  double right_c0_m = -1.8;
  bool send_dynamics = true;
  bool send_lanes = true;
  bool corrupt_dynamics_crc = false;  // VEHICLE_DYNAMICS with a wrong checksum
};

class ScriptedCar {
 public:
  explicit ScriptedCar(hal::MemoryBus& bus) : endpoint_(bus.connect("car")) {
    (void)endpoint_->open();
    (void)endpoint_->activate();
    received_.reserve(4096);
  }

  // The frames of one 10 ms tick (tick counts from 0; 20 Hz messages go out on every 5th tick).
  void send_tick(std::uint64_t tick) {
    if (state.send_dynamics) {
      hal::CanFrame vd = vehicle_dynamics(next(c_vd_), state.speed_mps, state.yaw_rate_rad_s);
      if (state.corrupt_dynamics_crc) vd.data[0] = static_cast<std::uint8_t>(vd.data[0] ^ 0x01);
      (void)endpoint_->send(vd);
    }
    (void)endpoint_->send(eps_status(next(c_eps_), state.eps_state, measured_deg_, 0.0, state.driver_torque_nm));
    if (tick % 5 == 0) {
      (void)endpoint_->send(lka_request(next(c_req_), state.lka_switch));
      if (state.send_lanes) {
        (void)endpoint_->send(lane_a(0x766, 3, -state.left_c0_m, 0.0, 0.0));
        (void)endpoint_->send(lane_b(0x767, 0.0, 60.0, true));
        (void)endpoint_->send(lane_a(0x768, 3, -state.right_c0_m, 0.0, 0.0));
        (void)endpoint_->send(lane_b(0x769, 0.0, 60.0, true));
      }
    }
  }

  // Takes what the firmware sent; the EPS follows a requested angle.
  void collect() {
    hal::CanFrame f;
    while (endpoint_->receive(std::span<hal::CanFrame>(&f, 1)) == 1) {
      if (received_.size() < received_.capacity()) received_.push_back(f);
      if (f.id == 0x200) {
        const Command c = read_command(f);
        if (c.request) measured_deg_ = c.angle_deg;
      }
    }
  }

  [[nodiscard]] const std::vector<hal::CanFrame>& received() const { return received_; }
  void clear_received() { received_.clear(); }
  hal::MemoryEndpoint& endpoint() { return *endpoint_; }

  CarState state;

 private:
  static std::uint8_t next(std::uint8_t& c) {
    const std::uint8_t v = c;
    c = static_cast<std::uint8_t>((c + 1) % 16);
    return v;
  }

  std::unique_ptr<hal::MemoryEndpoint> endpoint_;
  std::vector<hal::CanFrame> received_;
  double measured_deg_ = 0.0;
  std::uint8_t c_vd_ = 0, c_eps_ = 0, c_req_ = 0;
};

}  // namespace latctl::apptest
