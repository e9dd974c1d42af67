#pragma once
// A progress line for long work: "[stage] what  1234/5000 (24.7%)  45.2/s  ETA 1:23".
// On a terminal it redraws one line (at most 5 times a second); otherwise (logs, batch jobs) it
// prints a line every 10 s. Silent when disabled (--quiet).
#include <chrono>
#include <cstddef>
#include <string>

namespace metroloc {

class Progress {
 public:
  Progress(std::string prefix, std::string what, std::size_t total, bool enabled);
  ~Progress();
  void update(std::size_t done);
  void finish();

  // The text of one progress line (exposed for tests).
  static std::string format(const std::string& prefix, const std::string& what, std::size_t done,
                            std::size_t total, double elapsed_s);

 private:
  void print(bool final);
  std::string prefix_, what_;
  std::size_t total_, done_ = 0;
  bool enabled_, tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace metroloc
