#include "survey/util/same_file.h"

#include <sys/stat.h>

#include "survey/util/error.h"

namespace survey {

bool IsSameFile(const std::string& a, const std::string& b) {
  struct stat sa {
  }, sb{};
  if (a.empty() || b.empty() || ::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) {
    return false;
  }
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void CheckOutputsAreNotInputs(const std::vector<PathOption>& outputs,
                              const std::vector<PathOption>& inputs) {
  for (const PathOption& out : outputs) {
    if (out.path.empty() || out.path == "-") continue;
    for (const PathOption& in : inputs) {
      if (in.path.empty() || in.path == "-") continue;
      if (IsSameFile(out.path, in.path)) {
        throw OptionError(StrCat(out.option,
                                 " ",
                                 out.path,
                                 " is the same file as ",
                                 in.option,
                                 " ",
                                 in.path,
                                 ": refusing to overwrite an input"));
      }
    }
  }
}

}  // namespace survey
