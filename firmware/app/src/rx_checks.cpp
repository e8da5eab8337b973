// RX checks: one table lookup per frame, then format, length, CRC, counter and value checks in that order.
#include "latctl/app/rx_checks.hpp"

#include "latctl/dbc/codec.hpp"
#include "latctl/dbc/e2e.hpp"

namespace latctl::app {

const char* to_string(RxResult r) noexcept {
  switch (r) {
    case RxResult::kAccepted: return "accepted";
    case RxResult::kUnknownId: return "unknown_id";
    case RxResult::kErrorFrame: return "error_frame";
    case RxResult::kWrongFormat: return "wrong_format";
    case RxResult::kTruncated: return "truncated";
    case RxResult::kWrongDlc: return "wrong_dlc";
    case RxResult::kOwnId: return "own_id";
    case RxResult::kOutOfOrder: return "out_of_order";
    case RxResult::kBadChecksum: return "bad_checksum";
    case RxResult::kCounterRepeated: return "counter_repeated";
    case RxResult::kCounterJump: return "counter_jump";
    case RxResult::kNotFinite: return "not_finite";
    case RxResult::kOutOfRange: return "out_of_range";
    case RxResult::kCount: break;
  }
  return "?";
}

const char* to_string(RxTableStatus s) noexcept {
  switch (s) {
    case RxTableStatus::kOk: return "ok";
    case RxTableStatus::kEmpty: return "RX table is empty";
    case RxTableStatus::kTooMany: return "RX table has more messages than kMaxRxMessages";
    case RxTableStatus::kNullDesc: return "RX table entry without a message descriptor";
    case RxTableStatus::kDuplicateId: return "RX table lists an id twice on one bus";
    case RxTableStatus::kBadBus: return "RX message on a bus index >= kMaxBuses";
    case RxTableStatus::kNoCycleTime: return "RX message without GenMsgCycleTime (no timeout can be derived)";
    case RxTableStatus::kBadTimeout: return "RX timeout_periods must be >= 1";
    case RxTableStatus::kBadLength: return "RX message length must be 1..64 bytes";
    case RxTableStatus::kBadId: return "RX message id out of range for its format";
    case RxTableStatus::kBadE2E: return "RX message E2E profile does not fit its payload";
    case RxTableStatus::kBadParams: return "E2E error weight and threshold must be >= 1";
    case RxTableStatus::kOwnIdInTable: return "an own transmit id is also received, or more than kMaxOwnTxIds";
  }
  return "?";
}

RxTableStatus RxChecker::configure(std::span<const RxSpec> table, const RxCheckParams& params,
                                   std::span<const std::uint32_t> own_tx_ids) noexcept {
  size_ = 0;
  own_tx_count_ = 0;
  for (auto& per_bus : standard_index_) per_bus.fill(kNoMessage);
  if (table.empty()) return RxTableStatus::kEmpty;
  if (table.size() > kMaxRxMessages) return RxTableStatus::kTooMany;
  if (params.e2e_error_weight == 0 || params.e2e_threshold == 0) return RxTableStatus::kBadParams;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const dbc::MessageDesc* d = table[i].desc;
    if (d == nullptr) return RxTableStatus::kNullDesc;
    if (d->cycle_time_ms == 0) return RxTableStatus::kNoCycleTime;
    if (table[i].bus >= kMaxBuses) return RxTableStatus::kBadBus;
    if (table[i].timeout_periods == 0) return RxTableStatus::kBadTimeout;
    if (d->length == 0 || d->length > dbc::kMaxPayloadBytes) return RxTableStatus::kBadLength;
    if (!dbc::e2e_is_valid(d->e2e, d->length)) return RxTableStatus::kBadE2E;
    if (d->id > (d->extended ? hal::kMaxExtendedId : hal::kMaxStandardId)) return RxTableStatus::kBadId;
    for (std::size_t j = 0; j < i; ++j) {
      if (table[j].desc->id == d->id && table[j].desc->extended == d->extended && table[j].bus == table[i].bus) {
        return RxTableStatus::kDuplicateId;
      }
    }
  }
  if (own_tx_ids.size() > kMaxOwnTxIds) return RxTableStatus::kOwnIdInTable;
  for (const std::uint32_t id : own_tx_ids) {
    if (id > hal::kMaxStandardId) return RxTableStatus::kBadId;
    for (const RxSpec& r : table) {
      if (!r.desc->extended && r.desc->id == id && r.bus == 0) return RxTableStatus::kOwnIdInTable;
    }
  }
  params_ = params;
  for (std::size_t i = 0; i < own_tx_ids.size(); ++i) own_tx_ids_[i] = own_tx_ids[i];
  own_tx_count_ = own_tx_ids.size();
  for (std::size_t i = 0; i < table.size(); ++i) {
    specs_[i] = table[i];
    timeout_ns_[i] = static_cast<std::int64_t>(table[i].timeout_periods) *
                     static_cast<std::int64_t>(table[i].desc->cycle_time_ms) * 1'000'000LL;
    if (!table[i].desc->extended) standard_index_[table[i].bus][table[i].desc->id] = static_cast<std::uint8_t>(i);
  }
  size_ = table.size();
  reset();
  return RxTableStatus::kOk;
}

void RxChecker::reset() noexcept {
  for (std::size_t i = 0; i < size_; ++i) states_[i] = State{};
  totals_.fill(0);
  frames_checked_ = 0;
  relay_malfunction_ = false;
}

std::uint8_t RxChecker::index_of(std::uint32_t id, bool extended, std::uint8_t bus) const noexcept {
  if (bus >= kMaxBuses) return kNoMessage;
  if (!extended) return id < standard_index_[bus].size() ? standard_index_[bus][id] : kNoMessage;
  for (std::size_t i = 0; i < size_; ++i) {
    if (specs_[i].desc->extended && specs_[i].desc->id == id && specs_[i].bus == bus) {
      return static_cast<std::uint8_t>(i);
    }
  }
  return kNoMessage;
}

RxChecker::Verdict RxChecker::check(const hal::CanFrame& frame, std::int64_t rx_time_ns) noexcept {
  ++frames_checked_;
  Verdict v;
  if (frame.error) {
    v.result = RxResult::kErrorFrame;
  } else {
    v.index = index_of(frame.id, frame.extended, frame.bus);
    v.result = v.index == kNoMessage ? RxResult::kUnknownId : judge(v.index, frame, rx_time_ns);
    if (v.index == kNoMessage && !frame.extended && frame.bus == 0) {
      for (std::size_t i = 0; i < own_tx_count_; ++i) {
        if (own_tx_ids_[i] == frame.id) {
          v.result = RxResult::kOwnId;
          relay_malfunction_ = true;
        }
      }
    }
  }
  ++totals_[static_cast<std::size_t>(v.result)];
  if (v.index != kNoMessage) ++states_[v.index].stats.by_result[static_cast<std::size_t>(v.result)];
  return v;
}

RxResult RxChecker::judge(std::size_t index, const hal::CanFrame& frame, std::int64_t rx_time_ns) noexcept {
  const dbc::MessageDesc& d = *specs_[index].desc;
  State& s = states_[index];
  if (frame.remote || frame.fd) return RxResult::kWrongFormat;
  if (frame.len < d.length) return RxResult::kTruncated;
  if (frame.len > d.length || frame.len8_dlc != 0) return RxResult::kWrongDlc;
  const std::span<const std::uint8_t> payload(frame.data.data(), d.length);
  if (s.seen && rx_time_ns < s.last_accepted_ns) return RxResult::kOutOfOrder;
  if (s.seen && rx_time_ns - s.last_accepted_ns > timeout_ns_[index]) {
    // The gap fell between two cycles, none of which saw the message stale: a timeout all the same, judged on
    // arrival, and shown to the next cycle.
    if (s.fresh) {
      ++s.stats.timeouts;
      s.gap_pending = true;
    }
    s.fresh = false;
    s.have_counter = false;
  }

  unsigned lost = 0;  // counter values this frame skips beyond the corrupt frames: frames lost on the bus
  if (d.e2e.profile != dbc::E2EProfile::kNone) {
    const unsigned modulus = dbc::counter_modulus(d.e2e);
    const dbc::E2ECheck e = dbc::verify_e2e(d.e2e, d.id, payload);
    // configure() admitted only descriptors that fit their payload, and an unusable check reads checksum_ok false.
    if (!e.checksum_ok) {
      // A corrupt frame says nothing reliable about the sender's counter: the sequence is left as it was, and the
      // next good frame may be as many steps ahead as frames were lost to corruption (else one bad CRC would cost
      // the good frame after it too, as a counter jump).
      if (s.bad_crc_run + 2U < modulus) ++s.bad_crc_run;
      score_e2e(s, true);
      return RxResult::kBadChecksum;
    }
    // Without a counter there is no sequence: the run of corrupt frames stays 0 (modulus 1 leaves no room above).
    if (dbc::has_counter(d.e2e)) {
      const auto ahead = static_cast<unsigned>((e.counter + modulus - s.last_counter) % modulus);
      // Next in sequence: one step per corrupt frame since the last good one, plus up to e2e_max_lost_frames
      // frames lost on the bus; never a whole turn of the counter (ahead 0 is a repeat).
      const std::uint64_t window = std::uint64_t{1} + s.bad_crc_run + params_.e2e_max_lost_frames;
      const bool follows = ahead >= 1U && ahead <= window;
      if (s.have_counter && follows && ahead > 1U + s.bad_crc_run) lost = ahead - 1U - s.bad_crc_run;
      s.bad_crc_run = 0;
      if (s.have_counter && !follows) {
        const bool repeated = e.counter == s.last_counter;
        // Resynchronise on the frame (its CRC is good, so the counter is what the sender sent): the frame after
        // a jump is accepted again.
        s.last_counter = e.counter;
        score_e2e(s, true);
        return repeated ? RxResult::kCounterRepeated : RxResult::kCounterJump;
      }
      s.have_counter = true;
      s.last_counter = e.counter;
    }
  }

  bool not_finite = false;
  bool out_of_range = false;
  for (const dbc::SignalDesc& sig : d.signals) {
    const dbc::DecodeResult r = dbc::decode_signal(sig, payload);
    // Any other status than these three (kTruncated, kBadLayout): the signal cannot be read from this payload.
    if (r.status == dbc::DecodeStatus::kNotFinite) {
      not_finite = true;
    } else if (r.status == dbc::DecodeStatus::kOutOfRange) {
      out_of_range = true;
    } else if (r.status != dbc::DecodeStatus::kOk) {
      return RxResult::kTruncated;
    }
  }
  // The frame itself was intact (E2E passed): it counts as good for the E2E score even when a value is absurd;
  // frames lost before it count as one failure instead.
  if (d.e2e.profile != dbc::E2EProfile::kNone) score_e2e(s, lost != 0);
  s.stats.frames_lost += lost;
  if (not_finite) return RxResult::kNotFinite;
  if (out_of_range) return RxResult::kOutOfRange;

  s.seen = true;
  s.fresh = true;
  s.last_accepted_ns = rx_time_ns;
  return RxResult::kAccepted;
}

void RxChecker::score_e2e(State& s, bool failure) noexcept {
  const std::uint32_t cap = 2 * params_.e2e_threshold;
  if (failure) {
    s.e2e_score = s.e2e_score + params_.e2e_error_weight > cap ? cap : s.e2e_score + params_.e2e_error_weight;
    if (!s.e2e_failed && s.e2e_score >= params_.e2e_threshold) {
      s.e2e_failed = true;
      ++s.stats.e2e_failure_onsets;
    }
  } else {
    if (s.e2e_score > 0) --s.e2e_score;
    if (s.e2e_score == 0) s.e2e_failed = false;
  }
}

void RxChecker::update(std::int64_t now_ns) noexcept {
  for (std::size_t i = 0; i < size_; ++i) {
    State& s = states_[i];
    if (!s.seen) continue;
    s.gap_this_cycle = s.gap_pending;
    s.gap_pending = false;
    const bool fresh = now_ns - s.last_accepted_ns <= timeout_ns_[i] && !s.gap_this_cycle;
    if (s.fresh && !fresh && !s.gap_this_cycle) {  // (a gap judged on arrival was counted there)
      ++s.stats.timeouts;
      s.have_counter = false;
    }
    s.fresh = fresh;
  }
}

core::Health RxChecker::health(std::uint8_t index, std::int64_t now_ns) const noexcept {
  if (index >= size_ || !states_[index].seen) return core::Health::kInvalid;
  if (states_[index].gap_this_cycle) return core::Health::kStale;
  return now_ns - states_[index].last_accepted_ns <= timeout_ns_[index] ? core::Health::kFresh : core::Health::kStale;
}

bool RxChecker::e2e_failed(std::uint8_t index) const noexcept { return index < size_ && states_[index].e2e_failed; }

std::uint32_t RxChecker::e2e_score_max() const noexcept {
  std::uint32_t m = 0;
  for (std::size_t i = 0; i < size_; ++i) m = states_[i].e2e_score > m ? states_[i].e2e_score : m;
  return m;
}

std::uint32_t RxChecker::e2e_score(std::uint8_t index) const noexcept {
  return index < size_ ? states_[index].e2e_score : 0;
}

std::int64_t RxChecker::timeout_ns(std::uint8_t index) const noexcept { return index < size_ ? timeout_ns_[index] : 0; }

std::uint64_t RxChecker::frames_rejected() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < kRxResultCount; ++i) {
    if (is_rejected(static_cast<RxResult>(i))) n += totals_[i];
  }
  return n;
}

std::uint64_t RxChecker::frames_lost() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < size_; ++i) n += states_[i].stats.frames_lost;
  return n;
}

std::uint64_t RxChecker::frames_ignored() const noexcept {
  return totals_[static_cast<std::size_t>(RxResult::kUnknownId)] +
         totals_[static_cast<std::size_t>(RxResult::kErrorFrame)];
}

}  // namespace latctl::app
