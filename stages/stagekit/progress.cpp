#include "stagekit/progress.h"

#include <unistd.h>

#include <cstdio>

namespace metroloc {
namespace {

std::string clock(double s) {
  if (s < 0 || s > 1e7) return "?";
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

}  // namespace

Progress::Progress(std::string prefix, std::string what, std::size_t total, bool enabled)
    : prefix_(std::move(prefix)), what_(std::move(what)), total_(total), enabled_(enabled),
      tty_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() { finish(); }

std::string Progress::format(const std::string& prefix, const std::string& what, std::size_t done,
                             std::size_t total, double elapsed_s) {
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0.0;
  char buf[256];
  if (total > 0) {
    const double eta = rate > 0 ? (total - std::min(done, total)) / rate : -1;
    std::snprintf(buf, sizeof buf, "[%s] %s %zu/%zu (%.1f%%) %.1f/s ETA %s", prefix.c_str(), what.c_str(), done,
                  total, 100.0 * done / total, rate, clock(eta).c_str());
  } else {
    std::snprintf(buf, sizeof buf, "[%s] %s %zu %.1f/s elapsed %s", prefix.c_str(), what.c_str(), done, rate,
                  clock(elapsed_s).c_str());
  }
  return buf;
}

void Progress::update(std::size_t done) {
  done_ = done;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.2 : 10.0)) return;
  last_ = now;
  print(false);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (enabled_) print(true);
}

void Progress::print(bool final) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string line = format(prefix_, what_, done_, total_, elapsed);
  if (tty_)
    std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final ? "\n" : "");
  else
    std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

}  // namespace metroloc
