#pragma once
// Errors a stage reports, each with the exit code of the stage contract:
//   0 success, 1 anything else, 2 usage or configuration error, 3 bad or missing input data.
#include <stdexcept>
#include <string>

namespace metroloc {

enum ExitCode : int { kExitOk = 0, kExitFailure = 1, kExitUsage = 2, kExitBadInput = 3 };

// A wrong flag, an unknown config key, a value of the wrong type. Exit 2.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Missing, truncated or malformed input data. Exit 3. The message names the file and the field.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace metroloc
