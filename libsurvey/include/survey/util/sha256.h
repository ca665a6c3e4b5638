// SHA-256 (FIPS 180-4) of files: the surveys' source-file and model checksums,
// the ship files' manifests. Streams the file, so any size is fine.
#pragma once

#include <cstdint>
#include <string>

namespace survey {

// Lowercase hex digest of `size` bytes at `data`.
std::string Sha256Hex(const void* data, size_t size);

// Lowercase hex digest of a file's contents; `size_bytes` (optional) gets its
// size. Throws InputError if the file cannot be read.
std::string Sha256OfFile(const std::string& path, int64_t* size_bytes = nullptr);

namespace internal {
// Sha256Hex without the SHA-NI path (for tests comparing the two).
std::string PortableSha256Hex(const void* data, size_t size);
}  // namespace internal

}  // namespace survey
