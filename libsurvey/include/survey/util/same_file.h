// Refusing an output that is one of the inputs: compared by device and inode
// (stat), so another spelling, a `./` prefix, a symlink or a hard link to an
// input is caught as well.
#pragma once

#include <string>
#include <vector>

namespace survey {

// A path as given on the command line, with the option that gave it.
struct PathOption {
  std::string option;  // e.g. "--db", "-o", "image"
  std::string path;
};

// True if both paths exist and are the same file (device and inode).
bool IsSameFile(const std::string& a, const std::string& b);

// Throws OptionError "OPT PATH is the same file as OPT PATH: refusing to
// overwrite an input" if an output is the same file as an input. Empty paths
// and "-" (stdout) are skipped; an output that does not exist yet cannot be
// an input.
void CheckOutputsAreNotInputs(const std::vector<PathOption>& outputs,
                              const std::vector<PathOption>& inputs);

}  // namespace survey
