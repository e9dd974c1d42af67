#pragma once
// The rows of a numeric text file (internal to the trajectory readers): comment ('#') and blank
// lines skipped, fields split, each field parsed strictly with its line named in errors.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace metroloc::text_rows {

struct Row {
  std::size_t line = 0;             // 1-based line number in the file
  std::vector<std::string> fields;  // trimmed
};

// Separator: ' ' means any run of spaces or tabs, ',' a comma. Throws InputError if the file cannot
// be opened.
void forEachRow(const std::filesystem::path& file, char separator, const std::function<void(const Row&)>& visit);

// "<file>:<line>: " for messages.
std::string where(const std::filesystem::path& file, std::size_t line);

// A finite double; InputError "<file>:<line>: <name>: ..." otherwise.
double parseFinite(const std::string& text, const std::filesystem::path& file, std::size_t line, const char* name);
// A (signed, 64-bit) integer; InputError otherwise.
long long parseInteger(const std::string& text, const std::filesystem::path& file, std::size_t line, const char* name);

}  // namespace metroloc::text_rows
