// The per-cycle inputs CSV of a replay.
#include "latctl/app/inputs_csv.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "latctl/core/types.hpp"

namespace latctl::app {

namespace {

void add_double(std::string& s, double v) {
  s += ',';
  if (!std::isfinite(v)) {
    s += "nan";
    return;
  }
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  s.append(buf.data(), r.ptr);
}

void add_int(std::string& s, long long v) {
  s += ',';
  s += std::to_string(v);
}

// Seconds with nine decimals from integer nanoseconds (no rounding through a double).
void add_time(std::string& s, std::int64_t ns) {
  std::array<char, 40> buf{};
  const char* sign = ns < 0 ? "-" : "";
  const std::uint64_t a = ns < 0 ? 0 - static_cast<std::uint64_t>(ns) : static_cast<std::uint64_t>(ns);
  (void)std::snprintf(buf.data(), buf.size(), "%s%llu.%09llu", sign, static_cast<unsigned long long>(a / 1000000000ULL),
                      static_cast<unsigned long long>(a % 1000000000ULL));
  s += buf.data();
}

}  // namespace

const char* InputsCsvWriter::header() noexcept {
  return "t_s,speed_mps,yaw_rate_rad_s,swa_rad,swa_rate_rad_s,driver_torque_nm,eps_state,engage_request,"
         "speed_health,yaw_rate_health,eps_health,request_health,left_c0_m,left_c1_rad,left_health,right_c0_m,"
         "right_c1_rad,right_health";
}

InputsCsvWriter::InputsCsvWriter(const std::string& path) : path_(path), out_(path, std::ios::trunc) {
  if (!out_) throw std::runtime_error(path + ": cannot open the inputs CSV for writing");
  out_ << header() << '\n';
}

void InputsCsvWriter::row(std::int64_t tick_ns, const core::Inputs& in) {
  constexpr double kRadPerDeg = core::kPi / 180.0;
  line_.clear();
  add_time(line_, tick_ns);
  add_double(line_, in.speed_mps);
  add_double(line_, in.yaw_rate_rad_s);
  add_double(line_, in.swa_meas_deg * kRadPerDeg);
  add_double(line_, in.swa_rate_meas_deg_s * kRadPerDeg);
  add_double(line_, in.driver_torque_nm);
  add_int(line_, static_cast<int>(in.eps_state));
  add_int(line_, in.lka_request ? 1 : 0);
  add_int(line_, static_cast<int>(in.speed_health));
  add_int(line_, static_cast<int>(in.yaw_rate_health));
  add_int(line_, static_cast<int>(in.eps_health));
  add_int(line_, static_cast<int>(in.request_health));
  add_double(line_, in.left_lane.c0_m);
  add_double(line_, in.left_lane.c1_rad);
  add_int(line_, static_cast<int>(in.left_lane.health));
  add_double(line_, in.right_lane.c0_m);
  add_double(line_, in.right_lane.c1_rad);
  add_int(line_, static_cast<int>(in.right_lane.health));
  line_ += '\n';
  out_ << line_;
}

void InputsCsvWriter::close() {
  out_.flush();
  if (!out_) throw std::runtime_error(path_ + ": write error on the inputs CSV");
  out_.close();
}

}  // namespace latctl::app
