// Internal to sim: scene generation with an edit of the layout between
// planning and rendering (the flight world carves a lake and a forest out of
// the suburb this way; world.cc).
#pragma once

#include <functional>

#include "survey/sim/scene.h"

#include "road_network.h"
#include "site_plan.h"

namespace survey::sim::internal {

// Called once with the planned network and site (every epoch) and a seed of
// its own; may remove edges (Edge::removed, so no epoch has them), objects,
// and add water and trees. The truth road graph is built from the edited
// network, so image and truth stay consistent.
using SiteEdit = std::function<void(Network* network, SitePlan* plan, uint64_t seed)>;

// GenerateScene with `edit` applied (an empty edit: GenerateScene itself).
Scene GenerateEditedScene(const SceneOptions& options, const SiteEdit& edit);

}  // namespace survey::sim::internal
