// A flight recording through the navigator, frame by frame, scored against
// its truth (setup.h, report.h): what `survey navigate` runs.
#pragma once

#include <functional>

#include "survey/classify/model.h"
#include "survey/flight/recording.h"
#include "survey/nav/navigator.h"
#include "survey/replay/report.h"
#include "survey/replay/setup.h"
#include "survey/store/store.h"

namespace survey::replay {

// The navigator of a set-up recording, its NED frame at the recording's
// origin and its ground plane. Throws as nav::Navigator's constructor.
// `store`, `recording` must outlive it.
class FlightReplay {
 public:
  FlightReplay(const store::Store& store,
               const flight::Recording& recording,
               const classify::Model& model,
               const NavigatorSetup& setup);

  struct Progress {
    size_t frame = 0;   // frames done, from 1
    size_t frames = 0;  // frames to do
    double time_s = 0.0;
    int fixes = 0;
    FrameScore score;
  };
  // Feeds the IMU (and barometer) up to each frame, then the frame, for the
  // first `max_frames` frames (0 = all; frames before the initial state are
  // skipped), into `report`; `progress` (may be empty) after each frame.
  // Throws InputError for an unreadable frame.
  void Run(int max_frames,
           FlightReport* report,
           const std::function<void(const Progress&)>& progress = {});

  const nav::Navigator& navigator() const { return navigator_; }

 private:
  const flight::Recording& recording_;
  geo::LocalNed ned_;
  nav::Navigator navigator_;
  size_t imu_next_ = 0;
};

}  // namespace survey::replay
