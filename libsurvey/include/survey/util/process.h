// Process-wide settings that only a program's main() (or a benchmark's) may
// change: the library never calls these itself, so linking it changes nothing
// in a host program.
#pragma once

namespace survey {

// Tunes glibc's malloc for the extraction's tile-sized buffers (tens of MB
// allocated and freed per tile): blocks up to 32 MB come from the heap
// instead of fresh mmaps, and freed memory is kept up to 512 MB for the next
// tile rather than returned to the kernel. Without it an ingest spent about
// a third of its CPU time page-faulting the same buffers in again. Permanent
// for the process; idempotent; a no-op without glibc. Not thread-safe with
// concurrent allocation: call it first thing in main().
void KeepLargeBuffersInTheHeap();

}  // namespace survey
