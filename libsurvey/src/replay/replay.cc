#include "survey/replay/replay.h"

#include <algorithm>

namespace survey::replay {

FlightReplay::FlightReplay(const store::Store& store,
                           const flight::Recording& recording,
                           const classify::Model& model,
                           const NavigatorSetup& setup)
    : recording_(recording),
      ned_(recording.meta.origin),
      navigator_(store,
                 ned_,
                 model,
                 recording.camera,
                 recording.meta.GroundDownM(),
                 setup.initial,
                 setup.initial_covariance,
                 setup.options) {}

void FlightReplay::Run(int max_frames,
                       FlightReport* report,
                       const std::function<void(const Progress&)>& progress) {
  const flight::Recording& rec = recording_;
  const flight::RecordingMeta& meta = rec.meta;
  const double t0_s = meta.initial_state.t_s;
  // The IMU up to time t; samples before the initial state are not fed.
  auto feed_imu_until = [&](double t) {
    while (imu_next_ < rec.imu.size() && rec.imu[imu_next_].t_s <= t + 1e-9) {
      const flight::ImuSample& s = rec.imu[imu_next_++];
      if (s.t_s < t0_s - 1e-9) continue;
      nav::ImuSample n;
      n.time_s = s.t_s;
      n.specific_force_mps2 = s.accel_mps2;
      n.angular_rate_radps = s.gyro_radps;
      navigator_.AddImu(n, meta.origin.height_m - s.baro_height_m);
    }
  };
  const size_t n_frames =
      max_frames > 0 ? std::min<size_t>(max_frames, rec.frames.size()) : rec.frames.size();
  for (size_t f = 0; f < n_frames; ++f) {
    const flight::FrameRecord& fr = rec.frames[f];
    if (fr.t_s < t0_s) continue;
    feed_imu_until(fr.t_s);
    const raster::Image image = flight::ReadFrame(rec, f);
    const nav::FrameLog log = navigator_.AddFrame(fr.index, image);
    const FrameScore score = report->Add(f, log);
    if (progress) progress({f + 1, n_frames, log.time_s, report->fixes(), score});
  }
}

}  // namespace survey::replay
