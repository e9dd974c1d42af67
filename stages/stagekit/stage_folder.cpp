#include "stagekit/stage_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "stagekit/errors.h"

namespace fs = std::filesystem;

namespace metroloc {
namespace {

void fsyncPath(const fs::path& p) {
  int fd = ::open(p.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void fsyncTree(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) {
      int fd = ::open(e.path().c_str(), O_RDONLY);
      if (fd >= 0) {
        ::fsync(fd);
        ::close(fd);
      }
    } else if (e.is_directory()) {
      fsyncPath(e.path());
    }
  }
  fsyncPath(dir);
}

}  // namespace

StageFolder::StageFolder(fs::path runDir, std::string stage)
    : run_(std::move(runDir)), stage_(std::move(stage)), tmp_(run_ / (stage_ + ".tmp")), final_(run_ / stage_) {
  if (!fs::is_directory(run_)) throw InputError(run_.string() + ": run folder does not exist");
  const fs::path lock = run_ / ("." + stage_ + ".lock");
  lockFd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lockFd_ < 0) throw std::runtime_error(lock.string() + ": cannot create lock file: " + std::strerror(errno));
  if (::flock(lockFd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lockFd_);
    lockFd_ = -1;
    throw std::runtime_error(run_.string() + ": stage '" + stage_ + "' is already running on this run folder (" +
                             lock.string() + " is locked)");
  }
  std::error_code ec;
  fs::remove_all(tmp_, ec);  // left by a killed run
  if (ec) throw std::runtime_error(tmp_.string() + ": cannot remove stale folder: " + ec.message());
  fs::create_directories(tmp_);
}

StageFolder::~StageFolder() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
  if (lockFd_ >= 0) ::close(lockFd_);  // releases the flock
}

void StageFolder::commit() {
  if (committed_) return;
  fsyncTree(tmp_);
  if (fs::exists(final_)) {
    // Swap the complete new output with the old one in a single step, then delete the old.
    if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) != 0) {
      throw std::runtime_error("cannot swap " + tmp_.string() + " into " + final_.string() + ": " +
                               std::strerror(errno));
    }
    committed_ = true;
    std::error_code ec;
    fs::remove_all(tmp_, ec);  // now the old output
  } else {
    if (::rename(tmp_.c_str(), final_.c_str()) != 0) {
      throw std::runtime_error("cannot rename " + tmp_.string() + " to " + final_.string() + ": " +
                               std::strerror(errno));
    }
    committed_ = true;
  }
  fsyncPath(run_);
}

}  // namespace metroloc
