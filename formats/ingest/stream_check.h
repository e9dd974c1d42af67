#pragma once
// The stamps of one sensor's stream, checked message by message: counts and rate, gaps, duplicate
// and out-of-order stamps, clock jumps, and the offset between header stamps and bag record times.
// It decides which messages are kept so that every stream on disk is strictly increasing in time.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "formats/ingest/ingest_config.h"
#include "formats/rig.h"
#include "formats/ros/messages.h"

namespace metroloc {

// Seconds from integer nanoseconds without losing the sub-microsecond part of epoch-sized stamps.
double nsToSeconds(std::int64_t t_ns);

class StreamCheck {
 public:
  // `rate_hz`: the sensor's nominal rate; `time_offset_s` is added to every time (camera).
  StreamCheck(std::string sensor, double rate_hz, StampSource source, double time_offset_s, const IngestConfig& config);

  // The message's time in seconds if it is kept, nullopt if it is dropped (its stamp repeats or
  // precedes the last kept one by at most max_backward_jump_s). Throws InputError if the stamp
  // goes back by more than that.
  std::optional<double> accept(const MessageTimes& t);

  std::uint64_t messages() const { return messages_; }
  std::uint64_t kept() const { return kept_; }
  std::uint64_t gaps() const { return gaps_.count; }
  std::uint64_t duplicates() const { return duplicates_.count; }
  std::uint64_t outOfOrder() const { return outOfOrder_.count; }
  std::uint64_t clockJumps() const { return clockJumps_.count; }
  double nominalRate_hz() const { return rate_hz_; }
  double firstTime_s() const { return first_s_; }
  double lastTime_s() const { return last_s_; }
  // Kept messages per second over the kept span; 0 with fewer than two.
  double rate_hz() const;
  double meanBagMinusStamp_s() const { return messages_ ? sumBagMinusStamp_s_ / messages_ : 0.0; }

  // The stream's part of report.json (schema: output_schema/ingest_report.schema.json).
  nlohmann::ordered_json report() const;

 private:
  struct Events {
    std::uint64_t count = 0;
    nlohmann::ordered_json listed = nlohmann::ordered_json::array();
  };
  void note(Events& e, nlohmann::ordered_json event);

  std::string sensor_;
  double rate_hz_;
  StampSource source_;
  double offset_s_;
  IngestConfig config_;

  std::uint64_t messages_ = 0, kept_ = 0;
  std::int64_t lastKept_ns_ = 0;
  double first_s_ = 0.0, last_s_ = 0.0;
  double minPeriod_s_ = 0.0, maxPeriod_s_ = 0.0;
  MessageTimes previous_{};  // the previous message, kept or not, for clock jumps
  double minBagMinusStamp_s_ = 0.0, maxBagMinusStamp_s_ = 0.0, sumBagMinusStamp_s_ = 0.0;
  Events gaps_, duplicates_, outOfOrder_, clockJumps_;
  double longestGap_s_ = 0.0;
};

}  // namespace metroloc
