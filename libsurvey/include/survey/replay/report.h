// A navigated flight scored against the recording's truth, and its report
// files (the README's "survey navigate" section has the columns):
//   nav.csv       one row per frame: truth, aided and unaided estimates with
//                 their 1-sigmas, the frame's fix and updates, the
//                 registration against the truth, the modules' times;
//   matches.csv   one row per matched pair of an accepted fix (Fig. 13);
//   summary.json  the figures of the flight.
// Errors are horizontal; a frame without a truth sample within 20 ms of it
// has empty truth columns and is not scored.
#pragma once

#include <Eigen/Geometry>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "survey/flight/recording.h"
#include "survey/geo/camera.h"
#include "survey/nav/filter.h"
#include "survey/nav/navigator.h"

namespace survey::replay {

// An accepted fix more than this far from the truth is a false fix (issue 12).
inline constexpr double kFalseFixM = 8.0;

// The truth sample nearest to `t_s` if one is within 20 ms (the truth is at
// the IMU rate), else null; the last sample for a time after it.
const flight::TruthSample* TruthAt(const std::vector<flight::TruthSample>& truth, double t_s);

// Heading of ned_from_body, degrees clockwise from north in [0, 360).
double YawDeg(const Eigen::Quaterniond& ned_from_body);

// Horizontal length of the truth track, metres.
double FlightLengthM(const std::vector<flight::TruthSample>& truth);

// `v` with `digits` decimals; "" when not finite (an empty CSV field).
std::string FormatFixed(double v, int digits = 4);

// The figures of one frame, for progress lines.
struct FrameScore {
  double error_m = NAN;          // aided horizontal error (NaN without truth)
  double unaided_error_m = NAN;  // unaided
  double fix_error_m = NAN;      // of the frame's fix (across its line for dof 1)
};

// What summary.json names besides the figures.
struct ReportContext {
  std::string recording;  // "recording": the recording directory as given
  std::string store;      // "store": the store as given
  bool relative_updates = true;
};

// Scores frame logs (nav::Navigator::AddFrame) in order against the
// recording's truth and writes their rows (geodetic columns from the
// recording's NED origin). `recording` must outlive it.
class FlightReport {
 public:
  explicit FlightReport(const flight::Recording& recording);

  // The frame's rows and figures; `frame_number` is its position in the
  // recording (first_fix_frame counts in it).
  FrameScore Add(size_t frame_number, const nav::FrameLog& log);

  std::string NavCsv() const { return csv_.str(); }
  std::string MatchesCsv() const { return matches_.str(); }
  // summary.json's text (an object, newline-terminated). `duration_s` from
  // the initial state to the last IMU sample; `counts` the aided filter's.
  std::string SummaryJson(const ReportContext& context,
                          const flight::RecordingMeta& meta,
                          double duration_s,
                          const nav::UpdateCounts& counts) const;

  int frames() const { return frames_; }
  int fixes() const { return fixes_; }  // accepted
  int false_fixes() const { return false_fixes_; }
  int first_fix_frame() const { return first_fix_frame_; }  // -1: none yet
  // Over the frames from the first accepted fix on; 0 before.
  double RmseM() const;
  double max_error_m() const { return max_error_m_; }

 private:
  // Per-frame times of one module, milliseconds.
  struct Times {
    std::vector<double> values;
    double Median() const;
    double Mean() const;
  };

  const std::vector<flight::TruthSample>& truth_;
  geo::LocalNed ned_;
  std::ostringstream csv_, matches_;
  int frames_ = 0, fixes_ = 0, false_fixes_ = 0, rejected_ = 0, detected_ = 0, matched_ = 0;
  int first_fix_frame_ = -1;
  double sq_sum_ = 0.0, max_error_m_ = 0.0, unaided_final_m_ = 0.0, unaided_max_m_ = 0.0;
  double final_error_m_ = 0.0;
  int error_count_ = 0;
  Times extraction_, projection_, query_, matching_, registration_, update_, total_;
};

}  // namespace survey::replay
