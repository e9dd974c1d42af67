#include "report_run.h"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "stagekit/errors.h"

#ifndef METROLOC_DEFAULT_SCRIPTS_DIR
#define METROLOC_DEFAULT_SCRIPTS_DIR "scripts"
#endif
#ifndef METROLOC_PYTHON
#define METROLOC_PYTHON "/usr/bin/python3"
#endif

extern char** environ;

namespace fs = std::filesystem;

namespace metroloc {

fs::path reportScriptsDir() {
  if (const char* env = std::getenv("METROLOC_SCRIPTS_DIR"); env && *env) return env;
  return METROLOC_DEFAULT_SCRIPTS_DIR;
}

int runProcess(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (const int e = posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ); e != 0)
    throw std::runtime_error(argv[0] + ": cannot run: " + std::strerror(e));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(argv[0] + ": waitpid: " + std::strerror(errno));
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

void runReport(StageContext& ctx) {
  const Config& c = ctx.stageConfig();
  const std::string title = c.getString("title");
  const double spacing = c.getDouble("section_spacing_m");
  const int sections = c.getInt("max_sections");
  const int mapPoints = c.getInt("max_map_points");
  if (!(spacing > 0)) throw ConfigError("report.section_spacing_m: must be positive");
  if (sections < 1) throw ConfigError("report.max_sections: must be at least 1");
  if (mapPoints < 1000) throw ConfigError("report.max_map_points: must be at least 1000");

  // Every stage the page draws on: their manifests (each lists its outputs' digests) are the inputs.
  for (const char* s : {"ingest", "odometry", "refine", "export", "evaluate"}) ctx.requireStage(s);
  for (const char* f : {"truth/trajectory.tum", "truth/origin.json", "input/manifest.json"})
    if (fs::is_regular_file(ctx.runDir() / f)) ctx.readInput(f);

  const fs::path script = reportScriptsDir() / "report.py";
  if (!fs::is_regular_file(script)) throw std::runtime_error(script.string() + ": missing (set METROLOC_SCRIPTS_DIR)");
  const fs::path errorFile = ctx.out() / ".error";
  const int code = runProcess({METROLOC_PYTHON, script.string(), "--run", ctx.runDir().string(), "--out", ctx.out().string(),
                               "--title", title, "--section-spacing-m", fmt::format("{}", spacing), "--max-sections",
                               std::to_string(sections), "--max-map-points", std::to_string(mapPoints), "--error-file",
                               errorFile.string()});
  if (code == kExitBadInput && fs::is_regular_file(errorFile)) {
    std::ifstream in(errorFile);
    std::string line;
    std::getline(in, line);
    throw InputError(line);
  }
  if (code != 0) throw std::runtime_error(fmt::format("{}: exit {}", script.string(), code));
  if (!fs::is_regular_file(ctx.out() / "index.html")) throw std::runtime_error(script.string() + ": wrote no index.html");
  std::size_t images = 0;
  for (const auto& e : fs::directory_iterator(ctx.out()))
    if (e.path().extension() == ".png") ++images;
  ctx.count("images", static_cast<double>(images));
}

}  // namespace metroloc
