// The scenario's functions of time: the speed profile and the scripted events.
#include <algorithm>
#include <cmath>

#include "latctl/plant/scenario.hpp"

namespace latctl::plant {

SpeedProfile::SpeedProfile(std::vector<double> times_s, std::vector<double> speeds_mps)
    : t_(std::move(times_s)), v_(std::move(speeds_mps)) {}

double SpeedProfile::at(double t_s) const noexcept {
  if (t_s <= t_.front()) return v_.front();
  if (t_s >= t_.back()) return v_.back();
  const auto it = std::upper_bound(t_.begin(), t_.end(), t_s);
  const auto i = static_cast<std::size_t>(std::distance(t_.begin(), it));
  const double w = (t_s - t_[i - 1]) / (t_[i] - t_[i - 1]);
  return v_[i - 1] + w * (v_[i] - v_[i - 1]);
}

double SpeedProfile::max_mps() const noexcept { return *std::max_element(v_.begin(), v_.end()); }

int ScenarioEvents::lane_quality_override(double t_s, LaneSide side) const noexcept {
  int q = -1;
  for (const LaneDropout& d : dropouts) {
    const bool hits = d.lines == LaneSelection::kBoth || (d.lines == LaneSelection::kLeft && side == LaneSide::kLeft) ||
                      (d.lines == LaneSelection::kRight && side == LaneSide::kRight);
    if (hits && t_s >= d.start_s && t_s < d.end_s) q = q < 0 ? d.quality : std::min(q, d.quality);
  }
  return q;
}

double ScenarioEvents::driver_torque_nm(double t_s) const noexcept {
  double sum = 0.0;
  for (const DriverTorqueEvent& e : driver_torque) {
    if (t_s < e.start_s || t_s >= e.end_s) continue;
    double w = 1.0;
    if (e.ramp_s > 0.0) w = std::clamp(std::min(t_s - e.start_s, e.end_s - t_s) / e.ramp_s, 0.0, 1.0);
    sum += w * e.torque_nm;
  }
  return sum;
}

bool ScenarioEvents::eps_faulted(double t_s) const noexcept {
  return std::any_of(eps_faults.begin(), eps_faults.end(),
                     [t_s](const EpsFaultEvent& e) { return t_s >= e.start_s && t_s < e.end_s; });
}

bool ScenarioEvents::lka_on(double t_s) const noexcept {
  bool on = lka_initially_on;
  for (const LkaSwitchEvent& e : lka_switch) {
    if (e.at_s > t_s) break;
    on = e.on;
  }
  return on;
}

}  // namespace latctl::plant
