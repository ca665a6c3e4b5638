# The fuzz targets (README.md here): one LLVMFuzzerTestOneInput per decoder
# or parser, each with a committed seed corpus in corpus/<name>/.
#  - With -DSURVEY_FUZZ=ON (clang only; tools/fuzz.sh configures it) each is
#    a libFuzzer binary, the libraries built with ASan, UBSan and coverage.
#  - Otherwise each is linked with replay_main.cc and the test
#    fuzz.<name>.Corpus replays its corpus (crashing inputs found so far
#    included) in the normal suite.
set(SURVEY_FUZZ_CORPUS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/corpus")
set(SURVEY_STORE_SOURCE_DIR "${PROJECT_SOURCE_DIR}/libsurvey/src/store")

add_library(survey_fuzz_support STATIC fuzz_support.cc)
target_link_libraries(survey_fuzz_support PUBLIC survey_util PRIVATE survey_warnings)
target_include_directories(survey_fuzz_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
if(NOT SURVEY_FUZZ)
  add_library(survey_fuzz_replay STATIC replay_main.cc)
  target_link_libraries(survey_fuzz_replay PRIVATE survey_warnings)
endif()

# survey_add_fuzz_target(NAME [LIBS lib...] [INCLUDES dir...] [SOURCES file...]):
# NAME_fuzz from NAME_fuzz.cc.
set(SURVEY_FUZZ_TARGETS "")
function(survey_add_fuzz_target name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LIBS;INCLUDES;SOURCES")
  set(target ${name}_fuzz)
  add_executable(${target} ${target}.cc ${arg_SOURCES})
  target_link_libraries(${target} PRIVATE survey_fuzz_support ${arg_LIBS} survey_warnings)
  target_include_directories(${target} PRIVATE ${arg_INCLUDES})
  if(SURVEY_FUZZ)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    target_link_libraries(${target} PRIVATE survey_fuzz_replay)
    add_test(NAME fuzz.${name}.Corpus COMMAND ${target} "${SURVEY_FUZZ_CORPUS_DIR}/${name}")
    set_tests_properties(fuzz.${name}.Corpus PROPERTIES LABELS fuzz)
  endif()
  set(SURVEY_FUZZ_TARGETS ${SURVEY_FUZZ_TARGETS} ${target} PARENT_SCOPE)
endfunction()

survey_add_fuzz_target(spline_blob LIBS survey_store INCLUDES "${SURVEY_STORE_SOURCE_DIR}")
survey_add_fuzz_target(geometry_blob LIBS survey_store INCLUDES "${SURVEY_STORE_SOURCE_DIR}")
survey_add_fuzz_target(descriptor_blob LIBS survey_store INCLUDES "${SURVEY_STORE_SOURCE_DIR}")
survey_add_fuzz_target(ship_manifest LIBS survey_store)
survey_add_fuzz_target(model_yaml LIBS survey_classify)
survey_add_fuzz_target(labels LIBS survey_classify GDAL::GDAL)
survey_add_fuzz_target(eval_vector LIBS survey_eval GDAL::GDAL)
survey_add_fuzz_target(flight_json LIBS survey_flight)
survey_add_fuzz_target(flight_recording LIBS survey_flight)
# The recipe reader lives with the synth verb: its source compiled in, with
# the tools' include root.
survey_add_fuzz_target(synth_recipe LIBS survey_sim CLI11::CLI11
                       INCLUDES "${PROJECT_SOURCE_DIR}/libsurvey/include" "${PROJECT_SOURCE_DIR}/tools"
                       SOURCES "${PROJECT_SOURCE_DIR}/tools/synth_command.cc")

add_custom_target(survey_fuzz_targets DEPENDS ${SURVEY_FUZZ_TARGETS})
