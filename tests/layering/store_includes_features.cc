// Compiled by the test layering.WrongWayIncludeFailsToBuild with the store
// module's include path: store sits below features (README, "Architecture"),
// so this must not find the header.
#include "survey/features/network.h"
#include "survey/store/store.h"
