include(GoogleTest)

# One test binary per module folder: tests/<module>/*_test.cc -> <module>_test.
file(GLOB SURVEY_TEST_DIRS LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir ${SURVEY_TEST_DIRS})
  if(IS_DIRECTORY ${dir})
    get_filename_component(module ${dir} NAME)
    file(GLOB sources CONFIGURE_DEPENDS "${dir}/*_test.cc")
    if(sources)
      add_executable(${module}_test ${sources} "${CMAKE_CURRENT_SOURCE_DIR}/test_main.cc")
      target_link_libraries(${module}_test PRIVATE survey::survey survey_commands GTest::gtest
                            GDAL::GDAL survey_warnings)
      target_include_directories(${module}_test PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
      target_compile_definitions(${module}_test PRIVATE
        SURVEY_DATA_DIR="${SURVEY_DATA_DIR}"
        SURVEY_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
        SURVEY_BINARY="$<TARGET_FILE:survey_tool>")
      add_dependencies(${module}_test survey_tool)
      # A GTEST_SKIP (it prints why) counts as skipped, not as passed.
      gtest_discover_tests(${module}_test DISCOVERY_TIMEOUT 60
                           PROPERTIES LABELS ${module}
                           SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
    endif()
  endif()
endforeach()

# An installed survey works for another project: cmake --install into a
# temporary prefix, then tests/consumer (find_package(survey), survey::store
# and survey::features) configured, built and run.
add_test(NAME consumer.FindPackageBuildsAndRuns
         COMMAND ${CMAKE_COMMAND} -DSURVEY_BUILD_DIR=${CMAKE_BINARY_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
                 -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer.FindPackageBuildsAndRuns PROPERTIES LABELS consumer TIMEOUT 600
                     PASS_REGULAR_EXPRESSION "consumer ok")

# The layer rule holds: a wrong-way include (store including features) does
# not compile with the store module's include path, the same file with an
# allowed one does, and no libsurvey include goes around the include roots.
set(SURVEY_STORE_INCLUDES "$<TARGET_PROPERTY:survey_store,INCLUDE_DIRECTORIES>")
foreach(probe features util)
  add_test(NAME layering.StoreIncludes_${probe}
           COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only
                   "-I$<JOIN:${SURVEY_STORE_INCLUDES},;-I>"
                   ${CMAKE_CURRENT_SOURCE_DIR}/layering/store_includes_${probe}.cc
           COMMAND_EXPAND_LISTS)
endforeach()
set_tests_properties(layering.StoreIncludes_features PROPERTIES LABELS layering
  PASS_REGULAR_EXPRESSION "survey/features/network.h: No such file or directory")
set_tests_properties(layering.StoreIncludes_util PROPERTIES LABELS layering)
add_test(NAME layering.NoIncludeAroundTheModuleRoots
         COMMAND ${CMAKE_COMMAND} -DLIBSURVEY_DIR=${PROJECT_SOURCE_DIR}/libsurvey
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_includes.cmake)
set_tests_properties(layering.NoIncludeAroundTheModuleRoots PROPERTIES LABELS layering)

# The fuzz targets, replaying their corpora (tests/fuzz/README.md).
add_subdirectory(fuzz)
