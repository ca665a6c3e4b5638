cmake_minimum_required(VERSION 3.25)
project(survey VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

option(SURVEY_NATIVE "Build with -O3 -march=native (not portable)" OFF)
option(SURVEY_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SURVEY_FUZZ "Build tests/fuzz as libFuzzer targets, everything with ASan, UBSan and \
coverage (clang only; tools/fuzz.sh)" OFF)
option(SURVEY_WERROR "Treat compiler warnings as errors (CI builds with it)" OFF)
option(SURVEY_BUILD_TESTS "Build the tests" ON)
option(SURVEY_BUILD_BENCHMARKS "Build the benchmark programs" ON)
set(SURVEY_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real imagery for tests (../shared/data); tests that need it skip when absent")

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake" "/usr/share/cmake/geographiclib")

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs ximgproc)
find_package(GDAL 3 REQUIRED)
find_package(GeographicLib REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_library(survey_warnings INTERFACE)
target_compile_options(survey_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wno-deprecated-enum-enum-conversion)
if(SURVEY_WERROR)
  target_compile_options(survey_warnings INTERFACE -Werror)
endif()
if(SURVEY_NATIVE)
  add_compile_options(-O3 -march=native)
endif()
if(SURVEY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  # GCC 12 reports std::regex's std::function members as maybe-uninitialized
  # under -fsanitize at -O2 (a false positive its manual warns of; seen in
  # tests/cli/synth_cli_test.cc), which -Werror turns into a failed build.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()
if(SURVEY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SURVEY_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++ (tools/fuzz.sh)")
  endif()
  # Coverage for libFuzzer in every library; a UBSan report stops the run so
  # the fuzzer keeps the input. The fuzzer's own main is linked into the
  # targets only (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(libsurvey)
add_subdirectory(tools)

if(SURVEY_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# cpack -G DEB (in the build folder): a .deb of what cmake --install puts in
# place, depending on the Debian packages of the shared libraries it links.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME survey)
set(CPACK_PACKAGE_CONTACT "survey maintainers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Road-feature map databases from georeferenced satellite imagery (ARFEM)")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
