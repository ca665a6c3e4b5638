// The store's writer lock: one writing process per store at a time.
//
// SQLite serialises transactions, not work: two ingests into one store would
// interleave their tiles until one of them timed out on "database is locked"
// mid-run, and two creating one new store would race on its schema. So every
// writable open (Store with kReadWrite or kCreate, survey merge for its
// output) first takes this lock, and a second writer fails at once with a
// message naming the holder.
//
// The lock is flock(2) on `STORE.lock` beside the store, which holds the
// holder's pid, host, command and start time for that message. The kernel
// drops the flock when its process ends however it ends (kill -9 included),
// so a lock file left by a crashed writer is stale by construction: the next
// writer takes it over. The file is removed when the lock is released. On
// network file systems without flock the lock is only as good as theirs.
//
// Within one process the lock is reentrant (counted per store path), so a
// process may hold several writable Stores of one file.
//
// Thread-safety: construct and destroy from any thread.
#pragma once

#include <string>

namespace survey::store {

class WriterLock {
 public:
  // Takes the writer lock of the store at `store_path` (which need not exist
  // yet). Throws OutputError naming the holder when another process holds
  // it, or when the lock file cannot be created (read-only folder).
  explicit WriterLock(const std::string& store_path);
  ~WriterLock();
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;

  // The lock file of a store: STORE.lock.
  static std::string LockPath(const std::string& store_path);

 private:
  std::string key_;
};

}  // namespace survey::store
