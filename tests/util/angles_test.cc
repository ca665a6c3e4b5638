// The shared angle helpers (util/angles.h).
#include "survey/util/angles.h"

#include <gtest/gtest.h>

#include <cmath>

namespace survey {
namespace {

TEST(Angles, AzimuthClockwiseFromNorth) {
  EXPECT_DOUBLE_EQ(AzimuthDeg(0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(AzimuthDeg(1.0, 0.0), 90.0);
  EXPECT_DOUBLE_EQ(AzimuthDeg(0.0, -1.0), 180.0);
  EXPECT_DOUBLE_EQ(AzimuthDeg(-1.0, 0.0), 270.0);
  EXPECT_NEAR(AzimuthDeg(1.0, 1.0), 45.0, 1e-12);
  // Just west of north: below 360, never 360 itself.
  const double a = AzimuthDeg(-1e-300, 1.0);
  EXPECT_GE(a, 0.0);
  EXPECT_LT(a, 360.0);
  EXPECT_EQ(AzimuthDeg(0.0, 0.0), 0.0);
  // The factor is exactly the one the modules used (180 / pi).
  EXPECT_EQ(kDegPerRad, 57.29577951308232);
  EXPECT_EQ(kPi, M_PI);
}

TEST(Angles, DifferenceOnTheCircle) {
  EXPECT_DOUBLE_EQ(AngleDifferenceDeg(10.0, 350.0), 20.0);
  EXPECT_DOUBLE_EQ(AngleDifferenceDeg(350.0, 10.0), 20.0);
  EXPECT_DOUBLE_EQ(AngleDifferenceDeg(0.0, 180.0), 180.0);
  EXPECT_DOUBLE_EQ(AngleDifferenceDeg(-90.0, 630.0), 0.0);
  EXPECT_DOUBLE_EQ(AngleDifferenceDeg(45.0, 45.0), 0.0);
}

TEST(Angles, WrapInto0To360) {
  EXPECT_DOUBLE_EQ(Wrap360Deg(-10.0), 350.0);
  EXPECT_DOUBLE_EQ(Wrap360Deg(370.0), 10.0);
  EXPECT_DOUBLE_EQ(Wrap360Deg(360.0), 0.0);
  EXPECT_EQ(Wrap360Deg(-1e-20), 0.0);  // 360 - 1e-20 rounds to 360: wrapped to 0
}

TEST(Angles, SignedDifferenceInMinus180To180) {
  EXPECT_DOUBLE_EQ(SignedAngleDifferenceDeg(10.0, 350.0), 20.0);
  EXPECT_DOUBLE_EQ(SignedAngleDifferenceDeg(350.0, 10.0), -20.0);
  EXPECT_DOUBLE_EQ(SignedAngleDifferenceDeg(0.0, 180.0), 180.0);  // -180 is 180
  EXPECT_DOUBLE_EQ(SignedAngleDifferenceDeg(180.0, 0.0), 180.0);
  EXPECT_DOUBLE_EQ(SignedAngleDifferenceDeg(-90.0, 630.0), 0.0);
  EXPECT_DOUBLE_EQ(SignedAngleDifferenceDeg(725.0, -5.0), 10.0);
}

TEST(Angles, WrapIntoMinusPiToPi) {
  EXPECT_DOUBLE_EQ(WrapPiRad(0.5), 0.5);
  EXPECT_DOUBLE_EQ(WrapPiRad(-kPi), kPi);
  EXPECT_DOUBLE_EQ(WrapPiRad(kPi), kPi);
  EXPECT_NEAR(WrapPiRad(3.0 * kPi / 2.0), -kPi / 2.0, 1e-15);
  EXPECT_NEAR(WrapPiRad(-7.0 * kPi / 2.0), kPi / 2.0, 1e-15);
}

}  // namespace
}  // namespace survey
