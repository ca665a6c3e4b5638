// Angles: pi, the degree/radian factors, azimuths and differences on the
// circle. One definition for every module.
#pragma once

namespace survey {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRadPerDeg = kPi / 180.0;
inline constexpr double kDegPerRad = 180.0 / kPi;

// Azimuth of the direction (east, north), degrees clockwise from north (+y)
// in [0, 360); 0 for the zero vector.
double AzimuthDeg(double east, double north);

// Absolute difference of two angles on the circle, degrees in [0, 180]; the
// inputs may be any finite number of degrees.
double AngleDifferenceDeg(double a_deg, double b_deg);

// `deg` wrapped into [0, 360).
double Wrap360Deg(double deg);

// Signed difference a - b on the circle, degrees in (-180, 180].
double SignedAngleDifferenceDeg(double a_deg, double b_deg);

// `rad` wrapped into (-pi, pi].
double WrapPiRad(double rad);

}  // namespace survey
