// A size-limited tmpfs for the CLI tests that fill a disk for real. Mounting
// needs root (CI runs as root); elsewhere mounted() is false and reason()
// says why, for GTEST_SKIP.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace survey::testing {

class TmpfsDisk {
 public:
  TmpfsDisk(const std::string& dir, int64_t bytes) : dir_(dir) {
    std::filesystem::create_directories(dir_);
    const std::string size = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, size.c_str()) != 0) {
      reason_ = "cannot mount a " + std::to_string(bytes >> 10) + " kB tmpfs at " + dir_ + " (" +
                std::strerror(errno) + "; needs root, as in CI)";
      return;
    }
    mounted_ = true;
  }
  ~TmpfsDisk() {
    if (mounted_ && ::umount2(dir_.c_str(), MNT_DETACH) != 0) {
      ADD_FAILURE() << "umount " << dir_ << ": " << std::strerror(errno);
    }
  }
  TmpfsDisk(const TmpfsDisk&) = delete;
  TmpfsDisk& operator=(const TmpfsDisk&) = delete;

  bool mounted() const { return mounted_; }
  const std::string& reason() const { return reason_; }
  const std::string& dir() const { return dir_; }

  // Fills the disk to the last byte with the file `ballast`.
  void Fill() const {
    const std::string path = dir_ + "/ballast";
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(fd, 0) << path << ": " << std::strerror(errno);
    const std::vector<char> block(4096, 'x');
    for (;;) {
      const ssize_t n = ::write(fd, block.data(), block.size());
      if (n <= 0) break;
    }
    for (;;) {  // the last partial page, byte by byte
      if (::write(fd, block.data(), 1) != 1) break;
    }
    ::close(fd);
    ASSERT_EQ(std::filesystem::space(dir_).available, 0u) << dir_ << " is not full";
  }

 private:
  std::string dir_, reason_;
  bool mounted_ = false;
};

}  // namespace survey::testing
