#pragma once
// Layered YAML configuration with a typed schema.
//
// The defaults file (config/defaults.yaml) is both the default values and the schema: every key
// that may be set exists there, and the type of its default value is the type it must keep.
// Layers merge in order over the defaults; each layer may only set keys the defaults have, with
// values of the same kind. An error names the key, and the file and line it came from.
//
// Kinds inferred from a default: quoted scalar -> string; true/false -> bool; integer -> int;
// other number -> float (an integer is accepted); ~ (null) -> anything; plain text -> string;
// sequence -> sequence (of the first element's kind, if it has one); mapping -> mapping.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <yaml-cpp/yaml.h>

namespace metroloc {

class Config {
 public:
  // Loads the defaults (and schema) from a YAML file. Throws ConfigError if unreadable.
  static Config fromDefaultsFile(const std::filesystem::path& file);
  // Same, from YAML text (for tests); `source` names it in errors.
  static Config fromDefaultsText(const std::string& yaml, const std::string& source);

  // Merges a YAML file over the current values. Throws ConfigError("file:line: ...").
  void mergeFile(const std::filesystem::path& file);
  // Merges YAML text; `source` names it in errors.
  void mergeText(const std::string& yaml, const std::string& source);
  // Merges one "key.path=value" assignment (value parsed as YAML). Throws ConfigError.
  void mergeAssignment(const std::string& assignment);

  // The sub-tree at a dotted path as its own Config (same schema below that path).
  Config section(const std::string& path) const;
  bool has(const std::string& path) const;

  // Typed access to a value at a dotted path. Throws ConfigError naming the key.
  double getDouble(const std::string& path) const;
  int getInt(const std::string& path) const;
  bool getBool(const std::string& path) const;
  std::string getString(const std::string& path) const;
  std::vector<double> getDoubles(const std::string& path) const;
  YAML::Node node(const std::string& path) const;

  // Deterministic renderings (key order of the defaults file).
  std::string toYaml() const;
  nlohmann::json toJson() const;

  // The layers merged so far, in order (file paths or "--set key=value").
  const std::vector<std::string>& sources() const { return sources_; }

 private:
  Config(YAML::Node schema, YAML::Node values, std::string prefix, std::vector<std::string> sources);
  void mergeNode(const YAML::Node& overlay, const std::string& source);
  YAML::Node find(const std::string& path, bool schema) const;

  YAML::Node schema_;  // the defaults as loaded: kinds are read from here
  YAML::Node values_;  // current values, same shape as schema_
  std::string prefix_;  // dotted path of this (sub)config from the root, for messages
  std::vector<std::string> sources_;
};

}  // namespace metroloc
