#include "formats/ingest/stream_check.h"

#include <algorithm>
#include <cstdio>

#include "stagekit/errors.h"

namespace metroloc {

double nsToSeconds(std::int64_t t_ns) {
  const std::int64_t s = t_ns / 1000000000, rest = t_ns % 1000000000;
  return static_cast<double>(s) + static_cast<double>(rest) * 1e-9;
}

StreamCheck::StreamCheck(std::string sensor, double rate_hz, StampSource source, double time_offset_s,
                         const IngestConfig& config)
    : sensor_(std::move(sensor)), rate_hz_(rate_hz), source_(source), offset_s_(time_offset_s), config_(config) {}

void StreamCheck::note(Events& e, nlohmann::ordered_json event) {
  ++e.count;
  if (e.listed.size() < static_cast<std::size_t>(std::max(0, config_.max_listed_events))) e.listed.push_back(std::move(event));
}

std::optional<double> StreamCheck::accept(const MessageTimes& t) {
  const std::int64_t t_ns = source_ == StampSource::kHeader ? t.stamp_ns : t.bag_ns;
  const double t_s = nsToSeconds(t_ns) + offset_s_;
  const double bagMinusStamp_s = nsToSeconds(t.bag_ns - t.stamp_ns);
  if (messages_ == 0) {
    minBagMinusStamp_s_ = maxBagMinusStamp_s_ = bagMinusStamp_s;
  } else {
    minBagMinusStamp_s_ = std::min(minBagMinusStamp_s_, bagMinusStamp_s);
    maxBagMinusStamp_s_ = std::max(maxBagMinusStamp_s_, bagMinusStamp_s);
    // A clock jump: the header clock stepped differently from the recorder's clock.
    const double stampStep_s = nsToSeconds(t.stamp_ns - previous_.stamp_ns);
    const double bagStep_s = nsToSeconds(t.bag_ns - previous_.bag_ns);
    if (std::abs(stampStep_s - bagStep_s) > config_.clock_jump_s)
      note(clockJumps_, {{"t_s", t_s}, {"stamp_step_s", stampStep_s}, {"bag_step_s", bagStep_s}});
  }
  sumBagMinusStamp_s_ += bagMinusStamp_s;
  previous_ = t;
  ++messages_;

  if (kept_ > 0) {
    if (t_ns <= lastKept_ns_) {
      const double back_s = nsToSeconds(lastKept_ns_ - t_ns);
      if (back_s > config_.max_backward_jump_s) {
        char what[200];
        std::snprintf(what, sizeof what, "%s stamp goes back by %.9f s, from %.9f to %.9f s (ingest.max_backward_jump_s = %g)",
                      source_ == StampSource::kHeader ? "header" : "bag", back_s, last_s_, t_s, config_.max_backward_jump_s);
        throw InputError(what);
      }
      if (t_ns == lastKept_ns_) note(duplicates_, {{"t_s", t_s}});
      else note(outOfOrder_, {{"t_s", t_s}, {"back_s", back_s}});
      return std::nullopt;
    }
    const double period_s = t_s - last_s_;
    minPeriod_s_ = kept_ == 1 ? period_s : std::min(minPeriod_s_, period_s);
    maxPeriod_s_ = kept_ == 1 ? period_s : std::max(maxPeriod_s_, period_s);
    if (period_s > config_.gap_factor / rate_hz_) {
      note(gaps_, {{"t_s", last_s_}, {"dt_s", period_s}});
      longestGap_s_ = std::max(longestGap_s_, period_s);
    }
  } else {
    first_s_ = t_s;
  }
  lastKept_ns_ = t_ns;
  last_s_ = t_s;
  ++kept_;
  return t_s;
}

double StreamCheck::rate_hz() const {
  return kept_ >= 2 && last_s_ > first_s_ ? static_cast<double>(kept_ - 1) / (last_s_ - first_s_) : 0.0;
}

nlohmann::ordered_json StreamCheck::report() const {
  using json = nlohmann::ordered_json;
  auto events = [](const Events& e) { return json{{"count", e.count}, {"events", e.listed}}; };
  const json none;  // null where there is nothing to measure
  json r = {
      {"messages", messages_},
      {"kept", kept_},
      {"t_first_s", kept_ ? json(first_s_) : none},
      {"t_last_s", kept_ ? json(last_s_) : none},
      {"duration_s", kept_ ? json(last_s_ - first_s_) : none},
      {"rate_hz", kept_ >= 2 ? json(rate_hz()) : none},
      {"nominal_rate_hz", rate_hz_},
      {"period_s", kept_ >= 2 ? json{{"min", minPeriod_s_}, {"max", maxPeriod_s_}, {"mean", 1.0 / rate_hz()}} : none},
      {"gaps", events(gaps_)},
      {"duplicates", events(duplicates_)},
      {"out_of_order", events(outOfOrder_)},
      {"clock_jumps", events(clockJumps_)},
      {"bag_minus_stamp_s", messages_ ? json{{"min", minBagMinusStamp_s_}, {"max", maxBagMinusStamp_s_},
                                             {"mean", meanBagMinusStamp_s()}}
                                      : none},
  };
  r["gaps"]["longest_s"] = gaps_.count ? json(longestGap_s_) : none;
  return r;
}

}  // namespace metroloc
