// Compiled by the test layering.AllowedIncludeBuilds with the store module's
// include path (the control for store_includes_features.cc).
#include "survey/store/store.h"
#include "survey/util/error.h"
