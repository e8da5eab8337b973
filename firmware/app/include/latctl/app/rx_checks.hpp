// The table-driven receive checks (opendbc/panda style): for every message the controller reads, the expected
// period (the DBC's GenMsgCycleTime) and timeout, the payload length, CRC and counter continuity, and the range
// and finiteness of every decoded signal. A frame that fails any check is rejected, counted by class, and never
// reaches the signal store; persistent CRC/counter failures become the E2E flag the controller turns into FAULT.
// Real-time safe after configure(): noexcept, no heap, bounded time per frame (unknown ids: one table lookup).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "latctl/core/inputs.hpp"
#include "latctl/dbc/signal_desc.hpp"
#include "latctl/hal/can_frame.hpp"
#include "latctl/params/firmware.hpp"

namespace latctl::app {

// What the checks decided about one frame, in the order they are applied (the first failing check names it).
enum class RxResult : std::uint8_t {
  kAccepted,
  kUnknownId,        // not a message of the table (or extended where the table has standard): ignored
  kErrorFrame,       // a CAN error frame: not data, ignored
  kWrongFormat,      // a table id, but remote or CAN FD where the DBC has a classic data frame
  kTruncated,        // fewer payload bytes than the DBC length
  kWrongDlc,         // more payload bytes than the DBC length, or a raw DLC 9..15 on an 8-byte frame
  kOwnId,            // one of our own transmit ids from the bus: another node sends on it (relay malfunction)
  kOutOfOrder,       // stamped before the last accepted frame of its message
  kBadChecksum,      // CRC-8/SAE-J1850 mismatch
  kCounterRepeated,  // the same counter as the previous frame
  kCounterJump,      // a counter more than 1 + e2e_max_lost_frames ahead of the previous (mod its modulus)
  kNotFinite,        // a signal decodes to NaN or infinity
  kOutOfRange,       // a signal decodes outside its DBC [min|max]
  kCount
};

inline constexpr std::size_t kRxResultCount = static_cast<std::size_t>(RxResult::kCount);

[[nodiscard]] const char* to_string(RxResult r) noexcept;

// Ignored: not for us. Rejected: for us, but failed a check.
[[nodiscard]] constexpr bool is_ignored(RxResult r) noexcept {
  return r == RxResult::kUnknownId || r == RxResult::kErrorFrame;
}
[[nodiscard]] constexpr bool is_rejected(RxResult r) noexcept { return r != RxResult::kAccepted && !is_ignored(r); }
// Failures that feed the E2E score (the frame may be corrupt or the sender broken, not merely absent). An
// out-of-order frame is rejected without touching the counter sequence, so the genuine frame after it is accepted.
[[nodiscard]] constexpr bool is_e2e_failure(RxResult r) noexcept {
  return r == RxResult::kBadChecksum || r == RxResult::kCounterRepeated || r == RxResult::kCounterJump;
}

// One message the controller receives.
inline constexpr std::size_t kMaxBuses = 2;

struct RxSpec {
  const dbc::MessageDesc* desc = nullptr;  // id, length, cycle time, signals and E2E profile from the DBC
  std::uint32_t timeout_periods = 5;       // stale after this many periods without an accepted frame
  std::uint8_t bus = 0;                    // the bus it is received on (hal::CanFrame::bus), < kMaxBuses
};

struct RxCheckParams {
  // E2E persistence: a leaky score per message, +error_weight per CRC/counter failure, -1 per accepted frame,
  // capped at 2 * threshold. The failure is persistent (reported to the controller) from score >= threshold
  // until the score has drained back to 0. With 3 and 10: four failures in a row, or a sustained failure rate
  // above 1 in 4, set it; a single lost frame (one counter jump) does not. Declared in latctl/params/rx.def.
  std::uint32_t e2e_error_weight = params::default_of<std::uint32_t>(params::kRx, "e2e_error_weight");
  std::uint32_t e2e_threshold = params::default_of<std::uint32_t>(params::kRx, "e2e_threshold");
  // Frames that may be lost between two accepted ones: a counter up to 1 + this ahead (plus one per corrupt frame
  // between them) still follows, within the counter's modulus. The frame is accepted and the loss scored as one
  // failure (+e2e_error_weight): the score's arithmetic is that of the rejected frame it replaces, so a bus that
  // loses frames persistently still faults, while the data of the frame after a single loss is used.
  std::uint32_t e2e_max_lost_frames = params::default_of<std::uint32_t>(params::kRx, "e2e_max_lost_frames");
};

inline constexpr std::size_t kMaxRxMessages = 16;

struct RxMessageStats {
  std::array<std::uint64_t, kRxResultCount> by_result{};  // kAccepted and the rejection classes
  std::uint64_t timeouts = 0;            // transitions from fresh to stale (at a cycle, or a gap seen on arrival)
  std::uint64_t e2e_failure_onsets = 0;  // transitions into persistent E2E failure
  std::uint64_t frames_lost = 0;  // counter values skipped by frames whose E2E was intact (frames lost on the bus)
};

enum class RxTableStatus : std::uint8_t {
  kOk,
  kEmpty,
  kTooMany,  // more than kMaxRxMessages
  kNullDesc,
  kDuplicateId,   // the same id twice on one bus
  kBadBus,        // bus >= kMaxBuses
  kNoCycleTime,   // GenMsgCycleTime missing: no timeout could be derived
  kBadTimeout,    // timeout_periods == 0
  kBadLength,     // DBC length 0 or above 64 bytes
  kBadId,         // id out of range for its format
  kBadE2E,        // an E2E profile the payload cannot hold
  kBadParams,     // e2e_error_weight or e2e_threshold == 0
  kOwnIdInTable,  // an own transmit id is also a receive id, or too many own ids
};

inline constexpr std::size_t kMaxOwnTxIds = 8;

[[nodiscard]] const char* to_string(RxTableStatus s) noexcept;

class RxChecker {
 public:
  static constexpr std::uint8_t kNoMessage = 0xFF;

  struct Verdict {
    RxResult result = RxResult::kUnknownId;
    std::uint8_t index = kNoMessage;  // table index of the message (kNoMessage for ignored frames)
  };

  // Validates and copies the table (the descriptors themselves must outlive the checker: they are the generated
  // constexpr tables, or a test's statics). On error the checker is left empty: every frame is unknown.
  // own_tx_ids: the standard ids this node transmits (on bus 0). A SocketCAN socket does not receive its own
  // frames, so one of them on bus 0 means another node sends on our id (panda's relay malfunction): the frame is
  // rejected as kOwnId and relay_malfunction() latches until reset().
  [[nodiscard]] RxTableStatus configure(std::span<const RxSpec> table, const RxCheckParams& params = {},
                                        std::span<const std::uint32_t> own_tx_ids = {}) noexcept;

  // Back to the state right after configure(): nothing received, statistics zero; the table is kept.
  void reset() noexcept;

  // Checks one frame received at rx_time_ns (on the caller's loop clock). Accepted frames refresh the message;
  // every frame is counted. A frame that arrives more than the timeout after the last accepted one of its message
  // is a timeout judged on arrival (the gap fell between two cycles): it is counted, restarts the counter
  // sequence, and the message is stale for the cycle that follows, whatever the frame.
  Verdict check(const hal::CanFrame& frame, std::int64_t rx_time_ns) noexcept;

  // Once per cycle, before the store is read: timeouts (counted on the fresh -> stale edge; a timed-out message
  // also loses its counter sequence, so the first frame after it restarts the sequence).
  void update(std::int64_t now_ns) noexcept;

  // Table index of a message on a bus, kNoMessage when not in the table.
  [[nodiscard]] std::uint8_t index_of(std::uint32_t id, bool extended, std::uint8_t bus = 0) const noexcept;

  [[nodiscard]] core::Health health(std::uint8_t index, std::int64_t now_ns) const noexcept;
  [[nodiscard]] bool e2e_failed(std::uint8_t index) const noexcept;
  [[nodiscard]] bool relay_malfunction() const noexcept { return relay_malfunction_; }
  // The largest E2E score over the table (0 .. 2 * threshold): the error rate's leaky counter, as reported.
  [[nodiscard]] std::uint32_t e2e_score_max() const noexcept;
  [[nodiscard]] std::uint32_t e2e_score(std::uint8_t index) const noexcept;
  [[nodiscard]] std::int64_t timeout_ns(std::uint8_t index) const noexcept;
  [[nodiscard]] const dbc::MessageDesc& desc(std::uint8_t index) const noexcept { return *specs_[index].desc; }
  [[nodiscard]] std::uint8_t bus(std::uint8_t index) const noexcept { return specs_[index].bus; }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] const RxMessageStats& stats(std::uint8_t index) const noexcept { return states_[index].stats; }
  // Totals over every frame checked, by result (kUnknownId and kErrorFrame included).
  [[nodiscard]] const std::array<std::uint64_t, kRxResultCount>& totals() const noexcept { return totals_; }
  [[nodiscard]] std::uint64_t total(RxResult r) const noexcept { return totals_[static_cast<std::size_t>(r)]; }
  [[nodiscard]] std::uint64_t frames_checked() const noexcept { return frames_checked_; }
  [[nodiscard]] std::uint64_t frames_rejected() const noexcept;
  [[nodiscard]] std::uint64_t frames_ignored() const noexcept;
  // Frames lost on the bus, over the table (RxMessageStats::frames_lost summed).
  [[nodiscard]] std::uint64_t frames_lost() const noexcept;

 private:
  struct State {
    bool seen = false;          // an accepted frame since start / reset
    bool fresh = false;         // as of the last update()
    bool have_counter = false;  // the counter sequence is established
    std::uint8_t last_counter = 0;
    std::int64_t last_accepted_ns = 0;
    bool gap_pending = false;      // a timeout seen on arrival, not yet shown to a cycle
    bool gap_this_cycle = false;   // stale for the cycle after update()
    std::uint8_t bad_crc_run = 0;  // corrupt frames since the last good one (their counters are unknown)
    std::uint32_t e2e_score = 0;
    bool e2e_failed = false;
    RxMessageStats stats;
  };

  RxResult judge(std::size_t index, const hal::CanFrame& frame, std::int64_t rx_time_ns) noexcept;
  void score_e2e(State& s, bool failure) noexcept;

  std::array<RxSpec, kMaxRxMessages> specs_{};
  std::array<std::int64_t, kMaxRxMessages> timeout_ns_{};
  std::array<State, kMaxRxMessages> states_{};
  std::size_t size_ = 0;
  RxCheckParams params_{};
  // Standard ids index straight into this, per bus (kNoMessage = not ours): an unknown id costs one load.
  std::array<std::array<std::uint8_t, 2048>, kMaxBuses> standard_index_{};
  std::array<std::uint64_t, kRxResultCount> totals_{};
  std::uint64_t frames_checked_ = 0;
  std::array<std::uint32_t, kMaxOwnTxIds> own_tx_ids_{};
  std::size_t own_tx_count_ = 0;
  bool relay_malfunction_ = false;
};

}  // namespace latctl::app
