#include "survey/util/date.h"

#include <gtest/gtest.h>

namespace survey {
namespace {

TEST(Date, OnlyDaysThatExist) {
  for (const char* ok : {"2011-06-01",
                         "2011-02-28",
                         "2012-02-29",
                         "2000-02-29",
                         "2011-12-31",
                         "2011-04-30",
                         "0001-01-01"}) {
    EXPECT_TRUE(IsCalendarDate(ok)) << ok;
  }
  for (const char* bad : {"2011-02-29",
                          "2011-02-30",
                          "1900-02-29",
                          "2011-13-01",
                          "2011-00-10",
                          "2011-04-31",
                          "2011-06-00",
                          "2011-6-1",
                          "20110601",
                          "2011/06/01",
                          "2011-06-01T00",
                          "",
                          "abcd-ef-gh",
                          "2011-06-1a"}) {
    EXPECT_FALSE(IsCalendarDate(bad)) << bad;
  }
}

}  // namespace
}  // namespace survey
