#pragma once
// Version of the metroloc tools and the git revision they were built from (generated at build time).
namespace metroloc {
const char* toolVersion();
const char* gitRevision();
}  // namespace metroloc
