#include "stagekit/manifest.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <ctime>

#include "stagekit/digest.h"
#include "stagekit/errors.h"
#include "stagekit/version.h"

namespace fs = std::filesystem;

namespace metroloc {
namespace {

nlohmann::json fileEntry(const fs::path& base, const fs::path& file) {
  std::error_code ec;
  fs::path rel = fs::relative(file, base, ec);
  std::string shown = (ec || rel.empty() || rel.string().rfind("..", 0) == 0) ? fs::absolute(file).string() : rel.string();
  return {{"path", shown}, {"bytes", static_cast<std::uint64_t>(fs::file_size(file))}, {"sha256", sha256File(file)}};
}

std::vector<fs::path> filesBelow(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

std::string isoUtc(std::chrono::system_clock::time_point t) {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
  std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms % 1000));
  return out;
}

Manifest::Manifest(std::string stage, std::string tool)
    : stage_(std::move(stage)), tool_(std::move(tool)), startedWall_(std::chrono::system_clock::now()),
      started_(std::chrono::steady_clock::now()) {}

void Manifest::setConfig(const nlohmann::json& config, const std::string& configYaml) {
  config_ = config;
  configDigest_ = sha256Hex(configYaml);
}

void Manifest::addInput(const fs::path& runDir, const fs::path& path) {
  if (fs::is_directory(path)) {
    for (const auto& f : filesBelow(path)) inputs_.push_back(fileEntry(runDir, f));
  } else if (fs::is_regular_file(path)) {
    inputs_.push_back(fileEntry(runDir, path));
  } else {
    throw InputError(path.string() + ": input does not exist");
  }
}

void Manifest::setCount(const std::string& key, double value) { counts_[key] = value; }

void Manifest::addWarning(const std::string& text) { warnings_.push_back(text); }

nlohmann::json Manifest::finish(const fs::path& outDir) const {
  nlohmann::json outputs = nlohmann::json::array();
  for (const auto& f : filesBelow(outDir))
    if (f.filename() != "manifest.json") outputs.push_back(fileEntry(outDir, f));

  rusage self{}, children{};
  getrusage(RUSAGE_SELF, &self);
  getrusage(RUSAGE_CHILDREN, &children);
  auto secs = [](const timeval& tv) { return tv.tv_sec + tv.tv_usec * 1e-6; };
  const double cpu = secs(self.ru_utime) + secs(self.ru_stime) + secs(children.ru_utime) + secs(children.ru_stime);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);

  return {
      {"schema", "metroloc.manifest/1"},
      {"stage", stage_},
      {"tool", {{"name", tool_}, {"version", toolVersion()}, {"git_revision", gitRevision()}}},
      {"host", host},
      {"config", config_},
      {"config_sha256", configDigest_},
      {"inputs", inputs_},
      {"outputs", outputs},
      {"started_utc", isoUtc(startedWall_)},
      {"finished_utc", isoUtc(std::chrono::system_clock::now())},
      {"wall_s", wall},
      {"cpu_s", cpu},
      {"peak_rss_bytes", static_cast<std::uint64_t>(std::max(self.ru_maxrss, children.ru_maxrss)) * 1024},
      {"threads", threads_},
      {"counts", counts_},
      {"warnings", warnings_},
  };
}

}  // namespace metroloc
