#pragma once
// The run folder and the atomic output folder of one stage.
//
// A run folder holds input/ (the recording), optional truth/ (simulated ground truth), and one
// folder per stage. A stage writes into <stage>.tmp/ and, when complete, swaps it into <stage>/
// in one rename (renameat2 RENAME_EXCHANGE when <stage>/ exists), so a reader sees either the
// previous complete output or the new one, never a half one. A stage killed before commit leaves
// <stage>.tmp/ behind, which the next run of that stage deletes. A lock file (.<stage>.lock, flock)
// keeps two runs of the same stage on the same run folder from overlapping.
#include <filesystem>
#include <string>

namespace metroloc {

class StageFolder {
 public:
  // Creates <run>/<stage>.tmp/ afresh and takes the stage lock. Throws if the lock is held.
  StageFolder(std::filesystem::path runDir, std::string stage);
  // Without commit(): deletes <stage>.tmp/ (an error or an exception left it half written).
  ~StageFolder();
  StageFolder(const StageFolder&) = delete;
  StageFolder& operator=(const StageFolder&) = delete;

  // Where the stage writes while it works.
  const std::filesystem::path& tmpDir() const { return tmp_; }
  // Where the output is once committed.
  const std::filesystem::path& finalDir() const { return final_; }

  // Makes the output visible atomically. Call once, after every file is written and closed.
  void commit();
  bool committed() const { return committed_; }

 private:
  std::filesystem::path run_;
  std::string stage_;
  std::filesystem::path tmp_;
  std::filesystem::path final_;
  int lockFd_ = -1;
  bool committed_ = false;
};

}  // namespace metroloc
