// The misregistration between two surveys from their rasters, for when the
// features cannot give it (too few intersections, too few centreline
// samples: the Puerto Rico pair). The newer raster is resampled onto the
// older one's pixel grid (through both georeferences), both become
// gradient-magnitude images (Gaussian 1 px, Sobel) zeroed outside the pixels
// valid in both, and cv::phaseCorrelate (Hanning window) gives the
// translation. Uncertainty: the same on the four quadrants; the reported
// sigma per axis is their spread (sample standard deviation) over sqrt(4),
// at least 0.25 px (a shift that varies over the image, as terrain parallax
// in an off-nadir image does, shows there). Refused (identity, `note` says
// why) when the whole image's peak response is below min_response, the
// shift exceeds max_shift_m, or a sigma exceeds max_sigma_m. Translation
// only (method "rasters"; the note gives the figures).
#pragma once

#include <string>

#include "survey/eval/geometry.h"
#include "survey/ingest/misregistration.h"

namespace survey::diff {

struct RasterRegistrationOptions {
  int max_size_px = 2048;  // the older raster is downsampled to this longer side
  double max_shift_m = 25.0;
  double min_response = 0.02;
  double max_sigma_m = 1.0;
};

// A(newer) ~ older in the frame (metres east/north), as the diff's
// misregistration. Throws InputError for an unreadable or ungeoreferenced
// raster.
ingest::Misregistration EstimateMisregistrationFromRasters(const std::string& older_image,
                                                           const std::string& newer_image,
                                                           const eval::LocalFrame& frame,
                                                           const RasterRegistrationOptions& o);

}  // namespace survey::diff
