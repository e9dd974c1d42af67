// metroloc-config: writes the effective config of each stage into RUN/effective-config/<stage>.yaml,
// only when it changed, so that Make's timestamps see config changes (scripts/metroloc.mk).
#include <fstream>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "stagekit/errors.h"
#include "stagekit/stage.h"

namespace fs = std::filesystem;
using namespace metroloc;

namespace {

// Writes `text` to `file` through a temporary and a rename, and only if the content differs.
bool writeIfChanged(const fs::path& file, const std::string& text) {
  if (fs::is_regular_file(file)) {
    std::ifstream in(file);
    std::stringstream ss;
    ss << in.rdbuf();
    if (ss.str() == text) return false;
  }
  fs::create_directories(file.parent_path());
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error(tmp.string() + ": write failed");
  }
  fs::rename(tmp, file);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Writes each stage's effective config into RUN/effective-config/<stage>.yaml when it changed",
               "metroloc-config");
  CommonOptions options;
  std::vector<std::string> stages;
  bool all = false, print = false;
  addCommonOptions(app, options, false);
  app.add_option("--stage", stages, "Stage(s) to write the effective config of")->check(CLI::IsMember(stageNames()));
  app.add_flag("--all", all, "Every stage");
  app.add_flag("--print", print, "Print the effective config (whole, or of --stage) to stdout instead of writing");
  app.footer("Exit: 0 ok, 2 usage or config error (names the key and the file)");
  return runCli(argc, argv, app, options, [&]() {
    if (all) stages = stageNames();
    const Config config = loadConfig(options);
    if (print) {
      if (stages.empty()) std::cout << config.toYaml();
      for (const auto& s : stages) std::cout << "# " << s << "\n" << config.section(s).toYaml();
      return kExitOk;
    }
    if (options.run.empty()) throw ConfigError("--run is required unless --print is given");
    if (stages.empty()) throw ConfigError("name a stage with --stage, or use --all");
    if (!fs::is_directory(options.run)) throw InputError(options.run.string() + ": run folder does not exist");
    for (const auto& s : stages) {
      const fs::path file = options.run / "effective-config" / (s + ".yaml");
      if (writeIfChanged(file, config.section(s).toYaml())) spdlog::info("{} changed", file.string());
    }
    return kExitOk;
  });
}
