#pragma once
// SHA-256 digests of files and text (OpenSSL), as lowercase hex.
#include <filesystem>
#include <string>

namespace metroloc {

std::string sha256Hex(const std::string& bytes);
// Streams the file; throws InputError naming it if it cannot be read.
std::string sha256File(const std::filesystem::path& file);

}  // namespace metroloc
