#include "survey/util/atomic_file.h"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>

#include "survey/util/error.h"

namespace survey {
namespace {

namespace fs = std::filesystem;

std::string Reason(int err) { return std::strerror(err); }

// The process's umask (read once; umask(2) can only be read by setting it).
mode_t Umask() {
  static const mode_t mask = [] {
    const mode_t m = ::umask(022);
    ::umask(m);
    return m;
  }();
  return mask;
}

fs::path FolderOf(const fs::path& path) {
  const fs::path parent = path.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

// fsync of a file or folder; `what` names the output in the error.
void SyncPath(const std::string& path, bool folder, const std::string& what) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (folder ? O_DIRECTORY : 0));
  if (fd < 0) throw OutputError(StrCat(what, ": cannot sync: ", Reason(errno)));
  // Some file systems cannot sync a folder (EINVAL): nothing more to do then.
  if (::fsync(fd) != 0 && !(folder && errno == EINVAL)) {
    const int err = errno;
    ::close(fd);
    throw OutputError(StrCat(what, ": cannot write: ", Reason(err)));
  }
  ::close(fd);
}

// Runs `write`, turning anything but survey::Error into OutputError.
void RunWriter(const std::string& path,
               const std::string& temp,
               const std::function<void(const std::string&)>& write) {
  try {
    write(temp);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw OutputError(StrCat(path, ": cannot write: ", e.what()));
  }
}

// Every regular file and folder under `dir` (and `dir`) fsynced.
void SyncTree(const fs::path& dir, const std::string& what) {
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) SyncPath(e.path().string(), false, what);
    if (e.is_directory()) SyncPath(e.path().string(), true, what);
  }
  SyncPath(dir.string(), true, what);
}

// Moves the entries of `from` into the existing folder `to`, recursing into
// folders that exist on both sides.
void MoveInto(const fs::path& from, const fs::path& to, const std::string& what) {
  for (const fs::directory_entry& e : fs::directory_iterator(from)) {
    const fs::path dest = to / e.path().filename();
    std::error_code ec;
    if (e.is_directory() && fs::is_directory(dest, ec) && !fs::is_empty(dest, ec)) {
      MoveInto(e.path(), dest, what);
      continue;
    }
    if (::rename(e.path().c_str(), dest.c_str()) != 0) {
      throw OutputError(StrCat(what, ": cannot move ", dest.string(), " in: ", Reason(errno)));
    }
  }
  SyncPath(to.string(), true, what);
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  if (path_.empty()) throw OutputError("empty output path");
  const fs::path target(path_);
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw OutputError(StrCat(path_, ": is a folder, not a file"));
  const fs::path folder = FolderOf(target);
  if (!fs::is_directory(folder, ec)) {
    throw OutputError(StrCat(path_, ": cannot write: no such folder ", folder.string()));
  }
  const std::string ext = target.extension().string();
  std::string pattern =
      (folder / ("." + target.filename().string() + ".XXXXXX.tmp" + ext)).string();
  const int fd = ::mkstemps(pattern.data(), static_cast<int>(4 + ext.size()));
  if (fd < 0) throw OutputError(StrCat(path_, ": cannot write: ", Reason(errno)));
  // mkstemps makes the file private (0600): give it the mode a plain
  // create would, or the replaced file's.
  struct stat existing {};
  const mode_t mode =
      ::stat(path_.c_str(), &existing) == 0 ? (existing.st_mode & 07777) : (0666 & ~Umask());
  ::fchmod(fd, mode);
  // Held until commit or discard (RemoveStaleTemporaries); advisory, so
  // writers opening the temporary by name are not affected.
  ::flock(fd, LOCK_EX | LOCK_NB);
  lock_fd_ = fd;
  temp_ = pattern;
}

AtomicFile::~AtomicFile() { Discard(); }

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : path_(std::move(other.path_)),
      temp_(std::move(other.temp_)),
      lock_fd_(other.lock_fd_),
      synced_(other.synced_) {
  other.temp_.clear();
  other.lock_fd_ = -1;
}

AtomicFile& AtomicFile::operator=(AtomicFile&& other) noexcept {
  if (this != &other) {
    Discard();
    path_ = std::move(other.path_);
    temp_ = std::move(other.temp_);
    lock_fd_ = other.lock_fd_;
    synced_ = other.synced_;
    other.temp_.clear();
    other.lock_fd_ = -1;
  }
  return *this;
}

void AtomicFile::Write(std::string_view bytes) {
  SURVEY_CHECK(!temp_.empty()) << path_ << " already committed or discarded";
  synced_ = false;
  const int fd = ::open(temp_.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) throw OutputError(StrCat(path_, ": cannot write: ", Reason(errno)));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // n == 0 cannot happen for a regular file; treat it as a full disk.
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw OutputError(StrCat(path_, ": cannot write: ", Reason(err)));
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) throw OutputError(StrCat(path_, ": cannot write: ", Reason(errno)));
}

void AtomicFile::Sync() {
  SURVEY_CHECK(!temp_.empty()) << path_ << " already committed or discarded";
  if (!synced_) SyncPath(temp_, false, path_);
  synced_ = true;
}

void AtomicFile::Commit() {
  try {
    Sync();
    if (::rename(temp_.c_str(), path_.c_str()) != 0) {
      throw OutputError(StrCat(path_, ": cannot write: ", Reason(errno)));
    }
  } catch (...) {
    Discard();
    throw;
  }
  temp_.clear();
  if (lock_fd_ >= 0) ::close(lock_fd_);
  lock_fd_ = -1;
  SyncPath(FolderOf(path_).string(), true, path_);
}

void AtomicFile::Discard() noexcept {
  if (!temp_.empty()) ::unlink(temp_.c_str());
  temp_.clear();
  if (lock_fd_ >= 0) ::close(lock_fd_);
  lock_fd_ = -1;
}

int RemoveStaleTemporaries(const std::string& path) noexcept {
  int removed = 0;
  try {
    const fs::path target(path);
    const std::string prefix = "." + target.filename().string() + ".";
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(FolderOf(target), ec)) {
      const std::string name = e.path().filename().string();
      // .<name>.XXXXXX.tmp<ext>: six random characters, then ".tmp".
      if (name.size() < prefix.size() + 10 || name.rfind(prefix, 0) != 0 ||
          name.compare(prefix.size() + 6, 4, ".tmp") != 0) {
        continue;
      }
      if (!e.is_regular_file(ec)) continue;
      const int fd = ::open(e.path().c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0 && ::unlink(e.path().c_str()) == 0) ++removed;
      ::close(fd);
    }
  } catch (...) {
    // Best effort: a leftover stays.
  }
  return removed;
}

void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& temp_path)>& write) {
  AtomicFile file(path);
  RunWriter(path, file.temp_path(), write);
  file.Commit();
}

void WriteTextAtomically(const std::string& path, std::string_view bytes) {
  AtomicFile file(path);
  file.Write(bytes);
  file.Commit();
}

AtomicFile& AtomicFileGroup::Add(const std::string& path) {
  files_.push_back(std::make_unique<AtomicFile>(path));
  return *files_.back();
}

void AtomicFileGroup::Write(const std::string& path,
                            const std::function<void(const std::string& temp_path)>& write) {
  AtomicFile& file = Add(path);
  RunWriter(path, file.temp_path(), write);
}

void AtomicFileGroup::WriteText(const std::string& path, std::string_view bytes) {
  Add(path).Write(bytes);
}

void AtomicFileGroup::Commit() {
  // Every member synced before the first rename: a full disk fails the
  // group as a whole.
  for (auto& f : files_) f->Sync();
  for (auto& f : files_) f->Commit();
  files_.clear();
}

StagedDirectory::StagedDirectory(std::string target) : target_(std::move(target)) {
  if (target_.empty()) throw OutputError("empty output folder");
  fs::path t(target_);
  if (!t.has_filename()) t = t.parent_path();  // "dir/" -> "dir"
  std::error_code ec;
  if (fs::exists(t, ec) && !fs::is_directory(t, ec)) {
    throw OutputError(StrCat(target_, ": exists and is not a folder"));
  }
  const fs::path parent = FolderOf(t);
  // The parents this creates, deepest first, go again if it is not committed.
  for (fs::path p = fs::absolute(parent, ec); !p.empty() && !fs::exists(p, ec);
       p = p.parent_path()) {
    created_parents_.push_back(p.string());
  }
  fs::create_directories(parent, ec);
  if (!fs::is_directory(parent)) {
    throw OutputError(
        StrCat(target_, ": cannot create folder ", parent.string(), ec ? ": " + ec.message() : ""));
  }
  std::string pattern = (parent / ("." + t.filename().string() + ".staging-XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw OutputError(StrCat(target_, ": cannot create folder: ", Reason(errno)));
  }
  ::chmod(pattern.c_str(), 0777 & ~Umask());  // mkdtemp's is private (0700)
  staging_ = pattern;
  target_ = t.string();
}

StagedDirectory::~StagedDirectory() {
  if (committed_) return;
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);
  for (const std::string& dir : created_parents_) fs::remove(dir, ec);  // only if empty
}

void StagedDirectory::Commit() {
  SURVEY_CHECK(!committed_) << target_ << " committed twice";
  SyncTree(staging_, target_);
  std::error_code ec;
  if (!fs::exists(target_, ec) || fs::is_empty(target_, ec)) {
    // rename(2) replaces an empty folder.
    if (::rename(staging_.c_str(), target_.c_str()) != 0) {
      throw OutputError(StrCat(target_, ": cannot write: ", Reason(errno)));
    }
  } else {
    MoveInto(staging_, target_, target_);
    fs::remove_all(staging_, ec);
  }
  committed_ = true;
  SyncPath(FolderOf(target_).string(), true, target_);
}

}  // namespace survey
