#include "survey/util/angles.h"

#include <cmath>

namespace survey {

double AzimuthDeg(double east, double north) {
  double a = std::atan2(east, north) * kDegPerRad;
  if (a < 0.0) a += 360.0;
  if (a >= 360.0) a -= 360.0;
  return a;
}

double AngleDifferenceDeg(double a_deg, double b_deg) {
  const double d = std::fmod(std::abs(a_deg - b_deg), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

double Wrap360Deg(double deg) {
  double a = std::fmod(deg, 360.0);
  if (a < 0.0) a += 360.0;
  return a >= 360.0 ? 0.0 : a;
}

}  // namespace survey
