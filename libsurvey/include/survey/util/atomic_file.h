// Atomic outputs: a file or a folder appears whole under its name or not at
// all, and an existing one is left as it was when writing fails.
//
// A file is written to a temporary in the target's own folder (so the rename
// stays on one file system), fsynced, renamed over the target, and the folder
// is fsynced so the rename itself survives a crash. On every failure path (an
// exception from the writer, a short write, a full disk, a failed fsync or
// rename) the temporary is removed. Temporaries are hidden files named
// `.<name>.<random>.tmp<ext>` (the target's extension kept, for writers that
// pick a format by it); a SIGKILL can leave one, nothing else does. While
// an AtomicFile lives it holds an flock(2) on its temporary, so
// RemoveStaleTemporaries can tell a killed writer's leftover (no lock: the
// kernel dropped it with the process) from a live one.
//
// Multi-file outputs: AtomicFileGroup writes every file of a group before it
// renames any; StagedDirectory stages a folder next to its target and renames
// it into place as one.
//
// Errors are OutputError naming the target (survey::Error from a writer
// passes through unchanged, other std::exceptions become OutputError).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace survey {

// One output file being written. Not copyable; movable.
class AtomicFile {
 public:
  // Creates a unique empty temporary next to `path`. Throws OutputError if
  // the folder does not exist or is not writable, or `path` is a folder.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary unless committed
  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&& other) noexcept;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& path() const { return path_; }       // the target
  const std::string& temp_path() const { return temp_; }  // write here

  // Replaces the temporary's content by `bytes`, every write checked.
  void Write(std::string_view bytes);
  // fsyncs the temporary (a full disk can surface only here).
  void Sync();
  // Sync(), rename over path(), fsync the folder. Throws OutputError; the
  // temporary is then removed and path() is as it was.
  void Commit();
  // Removes the temporary now.
  void Discard() noexcept;

 private:
  std::string path_, temp_;
  int lock_fd_ = -1;  // the temporary, flock'ed until committed or discarded
  bool synced_ = false;
};

// Removes the temporaries of `path` (`.<name>.XXXXXX.tmp<ext>` beside it)
// that no live AtomicFile holds: what a SIGKILL left. A writer that replaced
// its temporary by a new file (write callbacks may) holds no lock on it:
// call this only where no other process writes the same target. Returns the
// number removed; never throws.
int RemoveStaleTemporaries(const std::string& path) noexcept;

// `write(temp_path)` creates the content at temp_path (it may replace the
// empty file there), then the file is committed as AtomicFile::Commit does.
void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& temp_path)>& write);

// `bytes` to `path` atomically.
void WriteTextAtomically(const std::string& path, std::string_view bytes);

// Files that are committed together: every file is written to its temporary
// first; Commit() syncs them all, then renames them in the order added. A
// failure before Commit() leaves none of them behind.
class AtomicFileGroup {
 public:
  AtomicFileGroup() = default;
  AtomicFileGroup(const AtomicFileGroup&) = delete;
  AtomicFileGroup& operator=(const AtomicFileGroup&) = delete;

  // A new member targeting `path` (AtomicFile's constructor throws).
  AtomicFile& Add(const std::string& path);
  // Add(path) and `write(temp_path)` there.
  void Write(const std::string& path,
             const std::function<void(const std::string& temp_path)>& write);
  void WriteText(const std::string& path, std::string_view bytes);
  void Commit();

 private:
  std::vector<std::unique_ptr<AtomicFile>> files_;
};

// A folder output staged in a hidden temporary folder beside `target`
// (parents created). Commit(): every file in it is fsynced; if `target` does
// not exist or is an empty folder, the staging folder is renamed to it as
// one; if `target` is a folder holding files, the staged files are renamed
// into it one by one (replacing files of the same name, keeping the others).
// The destructor removes the staging folder, and the parents it created,
// unless committed.
class StagedDirectory {
 public:
  // Throws OutputError if `target` exists and is not a folder, or the
  // staging folder cannot be created.
  explicit StagedDirectory(std::string target);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  const std::string& target() const { return target_; }
  const std::string& path() const { return staging_; }  // write here
  void Commit();

 private:
  std::string target_, staging_;
  std::vector<std::string> created_parents_;
  bool committed_ = false;
};

}  // namespace survey
