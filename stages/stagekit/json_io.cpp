#include "stagekit/json_io.h"

#include <cmath>
#include <fstream>

#include "stagekit/errors.h"

namespace metroloc {

nlohmann::json readJsonFile(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string() + ": not JSON (" + e.what() + ")");
  }
}

void writeJsonFile(const std::filesystem::path& file, const nlohmann::json& doc) {
  std::ofstream f(file);
  f << doc.dump(1) << "\n";
  f.flush();
  if (!f) throw std::runtime_error(file.string() + ": write failed");
}

double jsonNumber(const nlohmann::json& doc, const std::string& field, const std::filesystem::path& file) {
  if (!doc.is_object() || !doc.contains(field)) throw InputError(file.string() + ": " + field + ": missing");
  const auto& v = doc[field];
  if (!v.is_number() || !std::isfinite(v.get<double>())) throw InputError(file.string() + ": " + field + ": not a finite number");
  return v.get<double>();
}

}  // namespace metroloc
