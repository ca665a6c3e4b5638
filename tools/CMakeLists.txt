file(GLOB SURVEY_TOOL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
list(REMOVE_ITEM SURVEY_TOOL_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/main.cc")

# The verbs as a library, so tests can call RunX() directly.
add_library(survey_commands STATIC ${SURVEY_TOOL_SOURCES})
target_include_directories(survey_commands PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(survey_commands PUBLIC survey::survey CLI11::CLI11 PRIVATE survey_warnings
                      GDAL::GDAL)
# survey navigate finds its report script (nav_report.py) in the source tree.
target_compile_definitions(survey_commands PRIVATE
                           SURVEY_TOOLS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

add_executable(survey_tool main.cc)
set_target_properties(survey_tool PROPERTIES OUTPUT_NAME survey)
target_link_libraries(survey_tool PRIVATE survey_commands survey_warnings)

if(SURVEY_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB SURVEY_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cc")
  foreach(src ${SURVEY_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE survey::survey benchmark::benchmark survey_warnings)
    target_compile_definitions(${name} PRIVATE SURVEY_BENCH_DATA_DIR="${SURVEY_DATA_DIR}")
  endforeach()
endif()

install(TARGETS survey_tool RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
