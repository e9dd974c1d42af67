#include "formats/trajectory/text_rows.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <system_error>

#include "stagekit/errors.h"

namespace metroloc::text_rows {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  if (separator == ' ') {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const std::size_t b = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > b) fields.push_back(line.substr(b, i - b));
    }
  } else {
    std::size_t b = 0;
    for (;;) {
      const std::size_t e = line.find(separator, b);
      fields.push_back(trim(line.substr(b, e == std::string::npos ? std::string::npos : e - b)));
      if (e == std::string::npos) break;
      b = e + 1;
    }
  }
  return fields;
}

}  // namespace

std::string where(const std::filesystem::path& file, std::size_t line) {
  return file.string() + ":" + std::to_string(line) + ": ";
}

void forEachRow(const std::filesystem::path& file, char separator, const std::function<void(const Row&)>& visit) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot be opened");
  std::string text;
  Row row;
  while (std::getline(in, text)) {
    ++row.line;
    const std::string t = trim(text);
    if (t.empty() || t[0] == '#') continue;
    row.fields = split(t, separator);
    visit(row);
  }
  if (in.bad()) throw InputError(file.string() + ": read error after line " + std::to_string(row.line));
}

double parseFinite(const std::string& text, const std::filesystem::path& file, std::size_t line, const char* name) {
  double value = 0.0;
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (text.size() > 1 && *begin == '+' && begin[1] != '-') ++begin;  // from_chars does not take a leading '+'
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || text.empty()) {
    throw InputError(where(file, line) + name + ": not a number: '" + text + "'");
  }
  if (!std::isfinite(value)) throw InputError(where(file, line) + name + ": " + text + " (must be finite)");
  return value;
}

long long parseInteger(const std::string& text, const std::filesystem::path& file, std::size_t line, const char* name) {
  long long value = 0;
  const char* begin = text.data();
  const char* end = begin + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || text.empty()) {
    throw InputError(where(file, line) + name + ": not an integer: '" + text + "'");
  }
  return value;
}

}  // namespace metroloc::text_rows
