// Calendar dates as the store keeps them (YYYY-MM-DD, the GeoPackage DATE
// format), proleptic Gregorian.
#pragma once

#include <string>

namespace survey {

// True for YYYY-MM-DD naming a day that exists: months 01-12, days up to
// the month's length, February 29 only in leap years (2011-02-29 is not,
// 2012-02-29 is).
bool IsCalendarDate(const std::string& date);

}  // namespace survey
