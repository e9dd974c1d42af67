#include "stagekit/stage.h"

#include <cstdlib>
#include <fstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <yaml-cpp/exceptions.h>

#include "stagekit/errors.h"
#include "stagekit/stage_folder.h"
#include "stagekit/version.h"

#ifndef METROLOC_DEFAULT_CONFIG_DIR
#define METROLOC_DEFAULT_CONFIG_DIR "config"
#endif

namespace fs = std::filesystem;

namespace metroloc {

const std::vector<std::string>& stageNames() {
  static const std::vector<std::string> names = {"ingest", "odometry", "refine", "export", "evaluate", "report"};
  return names;
}

void addCommonOptions(CLI::App& app, CommonOptions& o, bool runRequired) {
  auto* run = app.add_option("--run", o.run, "Run folder (holds input/, truth/ and one folder per stage)");
  if (runRequired) run->required();
  app.add_option("--config", o.configs, "YAML file merged over the defaults (repeatable, in order)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", o.sets, "Override one config value: key.path=value (repeatable)");
  app.add_option("--threads", o.threads, "Worker threads (0: all cores)")->check(CLI::NonNegativeNumber);
  app.add_option("--log-level", o.logLevel, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_flag("--quiet", o.quiet, "Only warnings and errors; no progress lines");
  app.set_version_flag("--version", std::string(app.get_name()) + " " + toolVersion() + " (git " + gitRevision() + ")");
}

fs::path configDir() {
  if (const char* env = std::getenv("METROLOC_CONFIG_DIR"); env && *env) return env;
  return METROLOC_DEFAULT_CONFIG_DIR;
}

Config loadConfig(const CommonOptions& o) {
  Config config = Config::fromDefaultsFile(configDir() / "defaults.yaml");
  if (!o.run.empty() && fs::is_regular_file(o.run / "config.yaml")) config.mergeFile(o.run / "config.yaml");
  for (const auto& f : o.configs) config.mergeFile(f);
  for (const auto& s : o.sets) config.mergeAssignment(s);
  return config;
}

int runCli(int argc, char** argv, CLI::App& app, const CommonOptions& o, const std::function<int()>& body) {
  const std::string name = app.get_name();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  auto logger = spdlog::stderr_color_mt(name);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
  logger->set_level(o.quiet ? spdlog::level::warn : spdlog::level::from_str(o.logLevel));
  spdlog::set_default_logger(logger);

  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));

  auto fail = [&](int code, const std::string& what) {
    std::fprintf(stderr, "%s: error: %s\n", name.c_str(), what.c_str());
    return code;
  };
  try {
    return body();
  } catch (const ConfigError& e) {
    return fail(kExitUsage, e.what());
  } catch (const InputError& e) {
    return fail(kExitBadInput, e.what());
  } catch (const YAML::Exception& e) {
    return fail(kExitBadInput, std::string("YAML: ") + e.what());
  } catch (const std::exception& e) {
    return fail(kExitFailure, e.what());
  }
}

StageContext::StageContext(std::string stage, const CommonOptions& options, Config config, StageFolder& folder,
                           Manifest& manifest)
    : stage_(std::move(stage)), options_(options), config_(std::move(config)),
      stageConfig_(config_.section(stage_)), folder_(folder), manifest_(manifest) {}

const fs::path& StageContext::out() const { return folder_.tmpDir(); }

void StageContext::readInput(const fs::path& path) {
  manifest_.addInput(options_.run, path.is_absolute() ? path : options_.run / path);
}

fs::path StageContext::requireStage(const std::string& upstream) {
  const fs::path m = options_.run / upstream / "manifest.json";
  if (!fs::is_regular_file(m)) {
    throw InputError(m.string() + ": missing; run metroloc-" + upstream + " on " + options_.run.string() + " first");
  }
  manifest_.addInput(options_.run, m);
  return options_.run / upstream;
}

void StageContext::warn(const std::string& text) {
  spdlog::warn("{}", text);
  manifest_.addWarning(text);
}

Progress StageContext::progress(const std::string& what, std::size_t total) const {
  return Progress(stage_, what, total, !options_.quiet);
}

int runStage(int argc, char** argv, const StageSpec& spec, const std::function<void(StageContext&)>& body,
             const std::function<void(CLI::App&)>& extraOptions) {
  const std::string tool = "metroloc-" + spec.name;
  CLI::App app(spec.summary, tool);
  app.footer("Reads:  " + spec.reads + "\nWrites: " + spec.writes + "\n" +
             "Config: section '" + spec.name + "' of config/defaults.yaml (see docs/RUN_FOLDER.md)\n" +
             "Exit:   0 ok, 1 failure, 2 usage or config error, 3 bad or missing input");
  CommonOptions options;
  addCommonOptions(app, options, true);
  if (extraOptions) extraOptions(app);
  return runCli(argc, argv, app, options, [&]() {
    Config config = loadConfig(options);
    const Config own = config.section(spec.name);
    StageFolder folder(options.run, spec.name);
    Manifest manifest(spec.name, tool);
    manifest.setConfig(own.toJson(), own.toYaml());
    manifest.setThreads(options.threads);
    StageContext ctx(spec.name, options, std::move(config), folder, manifest);
    spdlog::info("{} on {}", tool, options.run.string());
    body(ctx);
    const auto json = manifest.finish(folder.tmpDir());
    {
      std::ofstream out(folder.tmpDir() / "manifest.json");
      out << json.dump(2) << "\n";
      if (!out) throw std::runtime_error((folder.tmpDir() / "manifest.json").string() + ": write failed");
    }
    folder.commit();
    spdlog::info("{} done in {:.1f} s: {}", tool, json["wall_s"].get<double>(), folder.finalDir().string());
    return kExitOk;
  });
}

}  // namespace metroloc
