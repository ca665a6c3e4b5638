# libsurvey: one library, split into modules that depend only downstream:
#   util <- raster <- sim
#   util <- raster <- classify <- (roads <- features <- store <- diff|export, nav)
file(GLOB_RECURSE SURVEY_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc")
file(GLOB_RECURSE SURVEY_HEADERS CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/include/survey/*.h")

add_library(survey STATIC ${SURVEY_SOURCES} ${SURVEY_HEADERS})
add_library(survey::survey ALIAS survey)
target_include_directories(survey PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_compile_definitions(survey PUBLIC SURVEY_VERSION="${PROJECT_VERSION}")
target_link_libraries(survey
  PUBLIC ${OpenCV_LIBS} Eigen3::Eigen
  PRIVATE GDAL::GDAL ${GeographicLib_LIBRARIES} SQLite::SQLite3 Threads::Threads survey_warnings)
target_include_directories(survey SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_include_directories(survey SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
# The per-pixel classification kernels are worth the stronger vectoriser.
# They use GCC vector types in always-inlined helpers; -Wpsabi only notes
# that AVX vectors would be passed differently across a call, which never
# happens there.
set_source_files_properties(
  "${CMAKE_CURRENT_SOURCE_DIR}/src/classify/classifier.cc"
  "${CMAKE_CURRENT_SOURCE_DIR}/src/classify/features.cc"
  PROPERTIES COMPILE_OPTIONS "-O3;-Wno-psabi")
