// Sensor messages -> vehicle frames, controller frames -> what the EPS and the vehicle read.
#include "latctl/sim/vehicle_frames.hpp"

#include <cmath>
#include <span>
#include <type_traits>
#include <variant>

#include "latctl/core/types.hpp"
#include "latctl/dbc/e2e.hpp"
#include "latctl/dbc/lane_convention.hpp"
#include "latctl/dbc/latctl_messages.hpp"

namespace latctl::sim {

namespace msg = dbc::latctl_if;

namespace {

std::int64_t to_ns(double t_s) { return std::llround(t_s * 1e9); }

hal::CanFrame header(std::uint32_t id, std::uint8_t len, double t_s) {
  hal::CanFrame f;
  f.timestamp_ns = to_ns(t_s);
  f.id = id;
  f.len = len;
  return f;
}

std::span<std::uint8_t> payload(hal::CanFrame& f) { return {f.data.data(), f.len}; }

// Pushes the frame unless encoding failed; counts saturation.
void commit(const dbc::EncodeReport& r, const hal::CanFrame& f, std::vector<hal::CanFrame>& out,
            VehicleTxStats& stats) {
  if (!r.ok()) {
    ++stats.encode_failures;
    return;
  }
  if (r.saturated()) ++stats.saturated_frames;
  ++stats.frames;
  out.push_back(f);
}

template <typename A, typename B>
void encode_line(const plant::LaneLineMeasurement& line, const LaneFrameDefaults& d, double t_s,
                 std::vector<hal::CanFrame>& out, VehicleTxStats& stats) {
  // The one conversion of the lane sign convention lives in dbc/lane_convention.hpp.
  const dbc::LaneCoefficients me =
      dbc::iso8855_lane_to_mobileye({line.c0_m, line.c1_rad, line.c2_per_m, line.c3_per_m2});
  A a;
  a.lane_type = line.quality > 0 ? A::LaneType::kSolid : A::LaneType::kInvalid;
  a.quality = static_cast<std::uint8_t>(line.quality < 0 ? 0 : (line.quality > 3 ? 3 : line.quality));
  a.model_degree = line.quality > 0 ? A::ModelDegree::kCubic : A::ModelDegree::kNone;
  a.position_c0_m = me.c0_m;
  a.curvature_c2_per_m = me.c2_per_m;
  a.curvature_derivative_c3_per_m2 = me.c3_per_m2;
  a.marking_width_m = line.quality > 0 ? d.marking_width_m : 0.0;
  hal::CanFrame fa = header(A::kId, A::kLength, t_s);
  commit(msg::encode(a, payload(fa)), fa, out, stats);

  B b;
  b.heading_angle_c1_rad = me.c1;
  b.view_range_m = line.view_range_m;
  b.view_range_availability = line.quality > 0;
  hal::CanFrame fb = header(B::kId, B::kLength, t_s);
  commit(msg::encode(b, payload(fb)), fb, out, stats);
}

}  // namespace

void VehicleFrameEncoder::encode(const plant::SensorMessage& message, std::vector<hal::CanFrame>& out) {
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, plant::MotionSample>) {
          encode_motion(m, out);
        } else if constexpr (std::is_same_v<T, plant::EpsSample>) {
          encode_eps(m, out);
        } else if constexpr (std::is_same_v<T, plant::LkaSwitchSample>) {
          encode_lka(m, out);
        } else {
          encode_camera(m, out);
        }
      },
      message);
}

void VehicleFrameEncoder::encode_motion(const plant::MotionSample& m, std::vector<hal::CanFrame>& out) {
  msg::VehicleDynamics v;
  v.vehicle_speed_mps = m.speed_mps;
  v.yaw_rate_rad_s = m.yaw_rate_rad_s;
  hal::CanFrame f = header(msg::VehicleDynamics::kId, msg::VehicleDynamics::kLength, m.publish_time_s);
  const dbc::EncodeReport r = msg::encode(v, dynamics_counter_, payload(f));
  dynamics_counter_ = dbc::next_counter(dynamics_counter_);
  commit(r, f, out, stats_);
  msg::VehicleDynamics back;
  if (r.ok() && msg::decode(payload(f), back).length_ok) {
    sent_.speed_mps = back.vehicle_speed_mps;
    sent_.have_speed = true;
  }
}

void VehicleFrameEncoder::encode_eps(const plant::EpsSample& m, std::vector<hal::CanFrame>& out) {
  msg::EpsStatus e;
  e.eps_state =
      m.state == plant::EpsState::kFault ? msg::EpsStatus::EpsState::kFault : msg::EpsStatus::EpsState::kReady;
  e.steer_angle_deg = m.swa_rad * core::kDegPerRad;
  e.steer_rate_deg_s = m.swa_rate_rad_s * core::kDegPerRad;
  e.driver_torque_nm = m.driver_torque_nm;
  hal::CanFrame f = header(msg::EpsStatus::kId, msg::EpsStatus::kLength, m.publish_time_s);
  const dbc::EncodeReport r = msg::encode(e, eps_counter_, payload(f));
  eps_counter_ = dbc::next_counter(eps_counter_);
  commit(r, f, out, stats_);
  msg::EpsStatus back;
  if (r.ok() && msg::decode(payload(f), back).length_ok) {
    sent_.swa_deg = back.steer_angle_deg;
    sent_.have_swa = true;
  }
}

void VehicleFrameEncoder::encode_lka(const plant::LkaSwitchSample& m, std::vector<hal::CanFrame>& out) {
  msg::LkaRequest l;
  l.lka_switch = m.on;
  hal::CanFrame f = header(msg::LkaRequest::kId, msg::LkaRequest::kLength, m.publish_time_s);
  const dbc::EncodeReport r = msg::encode(l, lka_counter_, payload(f));
  lka_counter_ = dbc::next_counter(lka_counter_);
  commit(r, f, out, stats_);
}

void VehicleFrameEncoder::encode_camera(const plant::CameraFrame& m, std::vector<hal::CanFrame>& out) {
  encode_line<msg::LkaLeftLaneA, msg::LkaLeftLaneB>(m.left, lane_, m.publish_time_s, out, stats_);
  encode_line<msg::LkaRightLaneA, msg::LkaRightLaneB>(m.right, lane_, m.publish_time_s, out, stats_);
}

EcuFrameDecoder::Kind EcuFrameDecoder::decode(const hal::CanFrame& f) {
  if (f.extended || f.remote || f.error || f.fd) {
    ++stats_.ignored;
    return Kind::kIgnored;
  }
  const std::span<const std::uint8_t> data(f.data.data(), f.len);
  if (f.id == msg::SteeringCommand::kId) {
    if (f.len != msg::SteeringCommand::kLength) {
      ++stats_.bad_length;
      return Kind::kRejected;
    }
    const dbc::E2ECheck e2e = dbc::verify_e2e(msg::SteeringCommand::kDesc.e2e, f.id, data);
    if (!e2e.usable || !e2e.checksum_ok) {
      ++stats_.bad_checksum;
      return Kind::kRejected;
    }
    msg::SteeringCommand c;
    if (!msg::decode(data, c).ok() || !std::isfinite(c.steer_angle_cmd_deg)) {
      ++stats_.bad_values;
      return Kind::kRejected;
    }
    if (have_counter_ && !dbc::counter_follows(last_counter_, e2e.counter)) ++stats_.counter_errors;
    have_counter_ = true;
    last_counter_ = e2e.counter;
    command_ = {true, f.timestamp_ns, c.steer_angle_cmd_deg, c.steer_request};
    ++stats_.commands;
    return Kind::kCommand;
  }
  if (f.id == msg::LatctlStatus::kId) {
    if (f.len != msg::LatctlStatus::kLength) {
      ++stats_.bad_length;
      return Kind::kRejected;
    }
    msg::LatctlStatus s;
    if (!msg::decode(data, s).ok()) {
      ++stats_.bad_values;
      return Kind::kRejected;
    }
    status_ = {true,         f.timestamp_ns,    static_cast<core::Mode>(static_cast<std::uint8_t>(s.mode)),
               s.fault_bits, s.lateral_error_m, s.heading_error_rad};
    ++stats_.statuses;
    return Kind::kStatus;
  }
  ++stats_.ignored;
  return Kind::kIgnored;
}

}  // namespace latctl::sim
