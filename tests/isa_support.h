// Tests run once per kernel version (survey/util/isa.h): derive the fixture
// from IsaTest, write TEST_P(Suite, Name), and add SURVEY_ISA_TEST_SUITE(Suite).
// A version the CPU lacks is skipped with a message.
#pragma once

#include <gtest/gtest.h>

#include <optional>

#include "survey/util/isa.h"

namespace survey::testing {

class IsaTest : public ::testing::TestWithParam<Isa> {
 protected:
  void SetUp() override {
    if (static_cast<int>(GetParam()) > static_cast<int>(CpuIsa())) {
      GTEST_SKIP() << "this CPU has no " << IsaName(GetParam()) << " (best: " << IsaName(CpuIsa())
                   << ")";
    }
    isa_.emplace(GetParam());
  }
  void TearDown() override { isa_.reset(); }

 private:
  std::optional<ScopedIsa> isa_;
};

}  // namespace survey::testing

#define SURVEY_ISA_TEST_SUITE(suite)                                                             \
  INSTANTIATE_TEST_SUITE_P(                                                                      \
      Isa,                                                                                       \
      suite,                                                                                     \
      ::testing::Values(::survey::Isa::kAvx512, ::survey::Isa::kAvx2, ::survey::Isa::kBaseline), \
      [](const ::testing::TestParamInfo<::survey::Isa>& param) {                                 \
        return std::string(::survey::IsaName(param.param));                                      \
      })
