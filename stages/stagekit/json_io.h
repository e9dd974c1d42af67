#pragma once
// Reading and writing the small JSON files stages exchange (reports, georef, diagnostics), with
// the stage contract's errors: a missing or malformed input is an InputError naming the file.
#include <filesystem>

#include <nlohmann/json.hpp>

namespace metroloc {

// The parsed document; InputError "<file>: cannot open" or "<file>: not JSON (...)".
nlohmann::json readJsonFile(const std::filesystem::path& file);

// Written with one-space indentation and a final newline; std::runtime_error "<file>: write
// failed" when the stream fails (full disk, no permission). Stages write into their temporary
// folder, so a failure leaves no partial output behind.
void writeJsonFile(const std::filesystem::path& file, const nlohmann::json& doc);

// A finite number at doc[field]; InputError "<file>: <field>: missing" or "...: not a finite number".
double jsonNumber(const nlohmann::json& doc, const std::string& field, const std::filesystem::path& file);

}  // namespace metroloc
