#include "stagekit/config.h"

#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "stagekit/errors.h"

namespace metroloc {
namespace {

enum class Kind { Null, Bool, Int, Float, String, Seq, Map };

const char* kindName(Kind k) {
  switch (k) {
    case Kind::Null: return "anything";
    case Kind::Bool: return "a boolean (true or false)";
    case Kind::Int: return "an integer";
    case Kind::Float: return "a number";
    case Kind::String: return "a string";
    case Kind::Seq: return "a list";
    case Kind::Map: return "a mapping";
  }
  return "?";
}

bool looksBool(const std::string& s) {
  static const std::regex re("true|false|True|False|TRUE|FALSE");
  return std::regex_match(s, re);
}
bool looksInt(const std::string& s) {
  static const std::regex re("[-+]?[0-9]+");
  return std::regex_match(s, re);
}
bool looksFloat(const std::string& s) {
  static const std::regex re(
      "[-+]?([0-9]+\\.?[0-9]*|\\.[0-9]+)([eE][-+]?[0-9]+)?|[-+]?\\.(inf|Inf|INF)|\\.(nan|NaN|NAN)");
  return std::regex_match(s, re);
}
bool looksNull(const std::string& s) { return s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL"; }

// Kind of a node from its own text (used for defaults, and for values under a null default).
Kind kindOf(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return Kind::Null;
  if (n.IsSequence()) return Kind::Seq;
  if (n.IsMap()) return Kind::Map;
  if (n.Tag() == "!") return Kind::String;  // quoted scalar
  const std::string& s = n.Scalar();
  if (looksNull(s)) return Kind::Null;
  if (looksBool(s)) return Kind::Bool;
  if (looksInt(s)) return Kind::Int;
  if (looksFloat(s)) return Kind::Float;
  return Kind::String;
}

std::string where(const std::string& source, const YAML::Node& n) {
  if (n.Mark().line >= 0 && source.rfind("--set", 0) != 0)
    return source + ":" + std::to_string(n.Mark().line + 1);
  return source;
}

std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

// Does `value` fit the kind of `schema`? Returns an empty string or the reason it does not.
std::string mismatch(const YAML::Node& schema, const YAML::Node& value) {
  const Kind want = kindOf(schema);
  if (want == Kind::Null) return "";
  const Kind got = kindOf(value);
  bool ok = false;
  switch (want) {
    case Kind::Bool: ok = got == Kind::Bool; break;
    case Kind::Int: ok = got == Kind::Int; break;
    case Kind::Float: ok = got == Kind::Int || got == Kind::Float; break;
    case Kind::String: ok = value.IsScalar(); break;
    case Kind::Seq:
      ok = got == Kind::Seq;
      if (ok && schema.size() > 0) {
        for (std::size_t i = 0; i < value.size(); ++i) {
          if (!mismatch(schema[0], value[i]).empty()) {
            return std::string("expects a list of ") + kindName(kindOf(schema[0])) + ", element " +
                   std::to_string(i) + " is not";
          }
        }
      }
      break;
    case Kind::Map: ok = got == Kind::Map; break;
    case Kind::Null: ok = true; break;
  }
  if (ok) return "";
  std::string shown = value.IsScalar() ? "'" + value.Scalar() + "'" : kindName(got);
  return std::string("expects ") + kindName(want) + ", got " + shown;
}

void mergeInto(const YAML::Node& schema, YAML::Node values, const YAML::Node& overlay,
               const std::string& path, const std::string& source) {
  if (!overlay.IsDefined() || overlay.IsNull()) return;
  if (!overlay.IsMap()) {
    throw ConfigError(where(source, overlay) + ": '" + (path.empty() ? "<top level>" : path) +
                      "' expects a mapping of keys");
  }
  for (auto it = overlay.begin(); it != overlay.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    const std::string keyPath = join(path, key);
    const YAML::Node sub = schema[key];
    if (!sub.IsDefined()) {
      throw ConfigError(where(source, it->first) + ": unknown config key '" + keyPath + "'");
    }
    if (sub.IsMap()) {
      YAML::Node child = values[key];
      mergeInto(sub, child, it->second, keyPath, source);
      continue;
    }
    const std::string why = mismatch(sub, it->second);
    if (!why.empty()) {
      throw ConfigError(where(source, it->second) + ": config key '" + keyPath + "' " + why);
    }
    values[key] = YAML::Clone(it->second);
  }
}

nlohmann::json toJsonNode(const YAML::Node& schema, const YAML::Node& value) {
  if (!value.IsDefined() || value.IsNull()) return nullptr;
  if (value.IsMap()) {
    nlohmann::json j = nlohmann::json::object();
    for (auto it = value.begin(); it != value.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      YAML::Node sub = schema.IsMap() ? schema[key] : YAML::Node();
      j[key] = toJsonNode(sub, it->second);
    }
    return j;
  }
  if (value.IsSequence()) {
    nlohmann::json j = nlohmann::json::array();
    YAML::Node elem = schema.IsSequence() && schema.size() > 0 ? schema[0] : YAML::Node();
    for (std::size_t i = 0; i < value.size(); ++i) j.push_back(toJsonNode(elem, value[i]));
    return j;
  }
  Kind k = kindOf(schema);
  if (k == Kind::Null) k = kindOf(value);
  const std::string& s = value.Scalar();
  switch (k) {
    case Kind::Bool: return value.as<bool>();
    case Kind::Int: return value.as<long long>();
    case Kind::Float: return value.as<double>();
    default: return s;
  }
}

std::vector<std::string> splitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  std::string p;
  while (std::getline(ss, p, '.')) parts.push_back(p);
  return parts;
}

}  // namespace

Config::Config(YAML::Node schema, YAML::Node values, std::string prefix, std::vector<std::string> sources)
    : schema_(std::move(schema)), values_(std::move(values)), prefix_(std::move(prefix)), sources_(std::move(sources)) {}

Config Config::fromDefaultsText(const std::string& yaml, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(source + ": the defaults must be a mapping");
  return Config(root, YAML::Clone(root), "", {source});
}

Config Config::fromDefaultsFile(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string() + ": cannot read the configuration defaults");
  std::stringstream ss;
  ss << in.rdbuf();
  return fromDefaultsText(ss.str(), file.string());
}

void Config::mergeText(const std::string& yaml, const std::string& source) {
  YAML::Node overlay;
  try {
    overlay = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
  mergeNode(overlay, source);
}

void Config::mergeFile(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string() + ": cannot read config file");
  std::stringstream ss;
  ss << in.rdbuf();
  mergeText(ss.str(), file.string());
}

void Config::mergeNode(const YAML::Node& overlay, const std::string& source) {
  // All or nothing: a layer with an error leaves the values as they were.
  YAML::Node merged = YAML::Clone(values_);
  mergeInto(schema_, merged, overlay, prefix_, source);
  values_.reset(merged);
  sources_.push_back(source);
}

void Config::mergeAssignment(const std::string& assignment) {
  const std::string source = "--set " + assignment;
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError(source + ": expected key.path=value");
  }
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": invalid value for '" + key + "': " + e.msg);
  }
  if (!value.IsDefined()) value = YAML::Node(YAML::NodeType::Null);
  // Build {a: {b: value}} and merge it, so that the checks are the ones files get.
  const auto parts = splitPath(key);
  for (const auto& p : parts)
    if (p.empty()) throw ConfigError(source + ": empty component in key '" + key + "'");
  YAML::Node overlay = value;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    YAML::Node parent(YAML::NodeType::Map);
    parent[*it] = overlay;
    overlay.reset(parent);  // rebind the handle (operator= would assign through it)
  }
  // A null value sets a key to null only where the schema allows anything.
  if (value.IsNull()) {
    YAML::Node s = find(key, true);
    if (s.IsDefined() && kindOf(s) != Kind::Null)
      throw ConfigError(source + ": config key '" + join(prefix_, key) + "' needs a value");
  }
  mergeNode(overlay, source);
}

YAML::Node Config::find(const std::string& path, bool schema) const {
  YAML::Node n;
  n.reset(schema ? schema_ : values_);
  for (const auto& p : splitPath(path)) {
    if (!n.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& cn = n;  // const lookup: never inserts
    YAML::Node child = cn[p];
    if (!child.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    n.reset(child);  // rebind, do not assign through
  }
  return n;
}

bool Config::has(const std::string& path) const { return find(path, true).IsDefined(); }

Config Config::section(const std::string& path) const {
  YAML::Node s = find(path, true);
  if (!s.IsDefined() || !s.IsMap()) throw ConfigError("config has no section '" + join(prefix_, path) + "'");
  return Config(YAML::Clone(s), YAML::Clone(find(path, false)), join(prefix_, path), sources_);
}

YAML::Node Config::node(const std::string& path) const {
  YAML::Node n = find(path, false);
  if (!n.IsDefined()) throw ConfigError("config key '" + join(prefix_, path) + "' does not exist");
  return n;
}

double Config::getDouble(const std::string& path) const {
  YAML::Node n = node(path);
  try { return n.as<double>(); } catch (const YAML::Exception&) {}
  throw ConfigError("config key '" + join(prefix_, path) + "' is not a number");
}
int Config::getInt(const std::string& path) const {
  YAML::Node n = node(path);
  if (n.IsScalar() && looksInt(n.Scalar())) return n.as<int>();
  throw ConfigError("config key '" + join(prefix_, path) + "' is not an integer");
}
bool Config::getBool(const std::string& path) const {
  YAML::Node n = node(path);
  if (n.IsScalar() && looksBool(n.Scalar())) return n.as<bool>();
  throw ConfigError("config key '" + join(prefix_, path) + "' is not a boolean");
}
std::string Config::getString(const std::string& path) const {
  YAML::Node n = node(path);
  if (n.IsNull()) return "";
  if (n.IsScalar()) return n.Scalar();
  throw ConfigError("config key '" + join(prefix_, path) + "' is not a string");
}
std::vector<double> Config::getDoubles(const std::string& path) const {
  YAML::Node n = node(path);
  if (!n.IsSequence()) throw ConfigError("config key '" + join(prefix_, path) + "' is not a list");
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    try { out.push_back(n[i].as<double>()); } catch (const YAML::Exception&) {
      throw ConfigError("config key '" + join(prefix_, path) + "' element " + std::to_string(i) + " is not a number");
    }
  }
  return out;
}

std::string Config::toYaml() const {
  YAML::Emitter out;
  out << values_;
  return std::string(out.c_str()) + "\n";
}

nlohmann::json Config::toJson() const { return toJsonNode(schema_, values_); }

}  // namespace metroloc
