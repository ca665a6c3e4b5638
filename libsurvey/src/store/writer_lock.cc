#include "survey/store/writer_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include "survey/util/error.h"

namespace survey::store {
namespace {

struct Held {
  int fd = -1;
  int count = 0;
};

std::mutex& RegistryMutex() {
  static std::mutex m;
  return m;
}

std::map<std::string, Held>& Registry() {
  static std::map<std::string, Held> held;
  return held;
}

// The program and its verb ("survey ingest"): what the other writer's
// message names.
std::string ThisCommand() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string argv0, argv1;
  std::getline(in, argv0, '\0');
  std::getline(in, argv1, '\0');
  std::string command = std::filesystem::path(argv0).filename().string();
  if (!argv1.empty() && argv1[0] != '-') command += " " + argv1;
  return command.empty() ? "unknown command" : command;
}

std::string Holder() {
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0) std::strcpy(host, "unknown host");
  char since[32] = {};
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::strftime(since, sizeof(since), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return StrCat("pid ", getpid(), " on ", host, " (", ThisCommand(), ", since ", since, ")");
}

std::string ReadHolder(int fd) {
  char buffer[512] = {};
  const ssize_t n = pread(fd, buffer, sizeof(buffer) - 1, 0);
  std::string holder = n > 0 ? std::string(buffer, static_cast<size_t>(n)) : "";
  while (!holder.empty() && (holder.back() == '\n' || holder.back() == '\0')) holder.pop_back();
  return holder.empty() ? "another process (starting up)" : holder;
}

// The registry's key: one spelling per lock file.
std::string Key(const std::string& lock_path) {
  std::error_code ec;
  const auto canonical = std::filesystem::weakly_canonical(lock_path, ec);
  return ec ? std::filesystem::absolute(lock_path).lexically_normal().string() : canonical.string();
}

// Takes the flock of `lock_path` and writes this process into it; returns
// the descriptor. Throws OutputError if another process holds it.
int Acquire(const std::string& store_path, const std::string& lock_path) {
  // A releasing holder unlinks the file while it holds the lock: a file
  // locked here after that is no longer the one at the path, so try again.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw OutputError(StrCat(
          store_path, ": cannot create the writer lock ", lock_path, ": ", std::strerror(errno)));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      const std::string holder = error == EWOULDBLOCK ? ReadHolder(fd) : "";
      ::close(fd);
      if (error == EWOULDBLOCK) {
        throw OutputError(StrCat(store_path,
                                 ": another writer has the store: ",
                                 holder,
                                 "; wait for it to finish (one writer per store; its lock ",
                                 lock_path,
                                 " goes when it ends)"));
      }
      throw OutputError(StrCat(
          store_path, ": cannot lock the writer lock ", lock_path, ": ", std::strerror(error)));
    }
    struct stat locked {
    }, named{};
    if (::fstat(fd, &locked) != 0 || ::stat(lock_path.c_str(), &named) != 0 ||
        locked.st_ino != named.st_ino || locked.st_dev != named.st_dev) {
      ::close(fd);
      continue;
    }
    // Ours; whatever it held (a crashed writer's details) is stale.
    const std::string holder = Holder() + "\n";
    if (::ftruncate(fd, 0) != 0 ||
        ::pwrite(fd, holder.data(), holder.size(), 0) != static_cast<ssize_t>(holder.size())) {
      const int error = errno;
      ::unlink(lock_path.c_str());
      ::close(fd);
      throw OutputError(StrCat(
          store_path, ": cannot write the writer lock ", lock_path, ": ", std::strerror(error)));
    }
    return fd;
  }
  throw OutputError(StrCat(store_path, ": the writer lock ", lock_path, " keeps changing"));
}

}  // namespace

std::string WriterLock::LockPath(const std::string& store_path) { return store_path + ".lock"; }

WriterLock::WriterLock(const std::string& store_path) {
  const std::string lock_path = LockPath(store_path);
  key_ = Key(lock_path);
  const std::lock_guard<std::mutex> guard(RegistryMutex());
  Held& held = Registry()[key_];
  if (held.count == 0) {
    try {
      held.fd = Acquire(store_path, lock_path);
    } catch (...) {
      Registry().erase(key_);
      throw;
    }
  }
  ++held.count;
}

WriterLock::~WriterLock() {
  const std::lock_guard<std::mutex> guard(RegistryMutex());
  auto it = Registry().find(key_);
  if (it == Registry().end() || --it->second.count > 0) return;
  // Unlinked while still locked: a writer waiting on this file finds it
  // gone and makes a fresh one (Acquire).
  ::unlink(key_.c_str());
  ::close(it->second.fd);
  Registry().erase(it);
}

}  // namespace survey::store
