#pragma once
// manifest.json: what a stage did, written last into its output folder
// (schema: output_schema/manifest.schema.json).
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace metroloc {

class Manifest {
 public:
  Manifest(std::string stage, std::string tool);

  // The effective config of the stage, as it ran.
  void setConfig(const nlohmann::json& config, const std::string& configYaml);
  void setThreads(int threads) { threads_ = threads; }
  // Records a file (or every file below a folder) the stage read, with its digest. Paths under
  // `runDir` are recorded relative to it.
  void addInput(const std::filesystem::path& runDir, const std::filesystem::path& path);
  void setCount(const std::string& key, double value);
  void addWarning(const std::string& text);
  const std::vector<std::string>& warnings() const { return warnings_; }

  // Completes the manifest: the files in `outDir` with their digests, times, CPU and memory.
  nlohmann::json finish(const std::filesystem::path& outDir) const;

 private:
  std::string stage_, tool_;
  nlohmann::json config_ = nlohmann::json::object();
  std::string configDigest_;
  int threads_ = 0;
  nlohmann::json inputs_ = nlohmann::json::array();
  nlohmann::json counts_ = nlohmann::json::object();
  std::vector<std::string> warnings_;
  std::chrono::system_clock::time_point startedWall_;
  std::chrono::steady_clock::time_point started_;
};

// ISO 8601 UTC with milliseconds, e.g. 2026-12-13T04:05:06.123Z.
std::string isoUtc(std::chrono::system_clock::time_point t);

}  // namespace metroloc
