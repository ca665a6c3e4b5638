// SHA-256 moved to util (survey/util/sha256.h) so the store can check ship
// file manifests; the ingest names stay for its callers.
#pragma once

#include "survey/util/sha256.h"

namespace survey::ingest {

using survey::Sha256Hex;
using survey::Sha256OfFile;

namespace internal {
using survey::internal::PortableSha256Hex;
}  // namespace internal

}  // namespace survey::ingest
