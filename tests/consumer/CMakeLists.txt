# A program outside the survey tree, built against an installed survey
# (cmake --install, then find_package(survey)): the CTest "consumer.
# FindPackageBuildsAndRuns" configures, builds and runs it.
cmake_minimum_required(VERSION 3.25)
project(survey_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(survey 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE survey::store survey::features)
