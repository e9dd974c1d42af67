#pragma once
// The one command-line layer every metroloc executable shares, and the stage runner.
//
//   metroloc-<stage> --run DIR [--config FILE]... [--set key.path=value]... [--threads N]
//                    [--log-level LEVEL] [--quiet] [--version] [--help]
//
// Effective config = config/defaults.yaml, then RUN/config.yaml if present, then each --config
// file in order, then each --set in order. Exit codes are those of errors.h.
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "stagekit/config.h"
#include "stagekit/manifest.h"
#include "stagekit/progress.h"

namespace CLI {
class App;
}

namespace metroloc {

// The stages of a run, in pipeline order.
const std::vector<std::string>& stageNames();

struct CommonOptions {
  std::filesystem::path run;
  std::vector<std::filesystem::path> configs;
  std::vector<std::string> sets;
  int threads = 0;  // 0: all cores
  std::string logLevel = "info";
  bool quiet = false;
};

// Adds the shared options to `app`. `runRequired`: --run is mandatory.
void addCommonOptions(CLI::App& app, CommonOptions& options, bool runRequired = true);

// The folder holding defaults.yaml: $METROLOC_CONFIG_DIR, else the source tree's config/.
std::filesystem::path configDir();

// Builds the effective configuration from the options (see the layering above).
Config loadConfig(const CommonOptions& options);

// Parses argv, sets up logging and the thread limit, runs `body` and maps exceptions to exit codes
// with a one-line error on stderr ("metroloc-x: error: ..."). Returns the exit code.
int runCli(int argc, char** argv, CLI::App& app, const CommonOptions& options, const std::function<int()>& body);

class StageFolder;

// What a stage body gets: its config, its output folder, and the manifest hooks.
class StageContext {
 public:
  StageContext(std::string stage, const CommonOptions& options, Config config, StageFolder& folder,
               Manifest& manifest);

  const std::string& stage() const { return stage_; }
  const std::filesystem::path& runDir() const { return options_.run; }
  // The whole merged config, and this stage's own section of it.
  const Config& config() const { return config_; }
  const Config& stageConfig() const { return stageConfig_; }
  // The folder to write into (<stage>.tmp/ until the stage completes).
  const std::filesystem::path& out() const;
  int threads() const { return options_.threads; }
  bool quiet() const { return options_.quiet; }

  // Records a file or folder the stage reads (digest in the manifest). Relative paths are in RUN.
  void readInput(const std::filesystem::path& path);
  // Records the manifest of an upstream stage as an input; InputError if that stage has not run.
  std::filesystem::path requireStage(const std::string& upstream);
  void count(const std::string& key, double value) { manifest_.setCount(key, value); }
  void warn(const std::string& text);
  Progress progress(const std::string& what, std::size_t total) const;

 private:
  std::string stage_;
  const CommonOptions& options_;
  Config config_;
  Config stageConfig_;
  StageFolder& folder_;
  Manifest& manifest_;
};

struct StageSpec {
  std::string name;     // "ingest", ...: the folder it writes and its config section
  std::string summary;  // one line for --help
  std::string reads;    // what it reads, for --help
  std::string writes;   // what it writes, for --help
};

// main() of a stage: parses the shared options (and any `extraOptions`), then runs `body` in an
// atomic output folder and writes manifest.json when it returns.
int runStage(int argc, char** argv, const StageSpec& spec, const std::function<void(StageContext&)>& body,
             const std::function<void(CLI::App&)>& extraOptions = {});

}  // namespace metroloc
