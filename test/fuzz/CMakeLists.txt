# One harness per reader (docs/reliability.md). Each NAME_fuzz.cc defines
# LLVMFuzzerTestOneInput; it becomes
#   - with SIRVIO_FUZZ: the libFuzzer program fuzz_NAME (make fuzz runs it);
#   - otherwise: sirvio_fuzz_replay_NAME, the same code behind a plain main (replay_main.cc)
#     that feeds it every file of corpus/NAME and regressions/NAME, one CTest test each.
# A harness may be built twice under two names with different seed corpora (ground truth
# in 17 and 8 columns): sirvio_add_fuzz_harness(NAME SOURCE file DEPS ...).
add_library(sirvio_fuzz_support STATIC fuzz_support.cc)
target_include_directories(sirvio_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sirvio_fuzz_support PUBLIC sirvio_core)

set(SIRVIO_FUZZ_HARNESSES "" CACHE INTERNAL "")
# Builds every harness: sirvio_fuzz_harnesses (make fuzz, or for the replays `make test`).
add_custom_target(sirvio_fuzz_harnesses)

function(sirvio_add_fuzz_harness name)
  cmake_parse_arguments(ARG "" "SOURCE" "DEPS" ${ARGN})
  if(NOT ARG_SOURCE)
    set(ARG_SOURCE ${name}_fuzz.cc)
  endif()
  if(SIRVIO_FUZZ)
    add_executable(fuzz_${name} ${ARG_SOURCE})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set(target fuzz_${name})
  else()
    add_executable(sirvio_fuzz_replay_${name} ${ARG_SOURCE} replay_main.cc)
    set(target sirvio_fuzz_replay_${name})
    add_test(NAME fuzz_replay_${name}
             COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz TIMEOUT 60)
  endif()
  add_dependencies(sirvio_fuzz_harnesses ${target})
  target_compile_definitions(${target} PRIVATE SIRVIO_FUZZ_HARNESS="${name}")
  target_link_libraries(${target} PRIVATE sirvio_fuzz_support ${ARG_DEPS})
  set(SIRVIO_FUZZ_HARNESSES ${SIRVIO_FUZZ_HARNESSES} ${name} CACHE INTERNAL "")
endfunction()

sirvio_add_fuzz_harness(csv_reader)
sirvio_add_fuzz_harness(dataset_imu SOURCE dataset_csv_fuzz.cc)
sirvio_add_fuzz_harness(dataset_camera SOURCE dataset_csv_fuzz.cc)
sirvio_add_fuzz_harness(dataset_lrf SOURCE dataset_csv_fuzz.cc)
sirvio_add_fuzz_harness(dataset_groundtruth17 SOURCE dataset_csv_fuzz.cc)
sirvio_add_fuzz_harness(dataset_groundtruth8 SOURCE dataset_csv_fuzz.cc)
sirvio_add_fuzz_harness(sensor_yaml_camera SOURCE sensor_yaml_fuzz.cc)
sirvio_add_fuzz_harness(sensor_yaml_imu SOURCE sensor_yaml_fuzz.cc)
sirvio_add_fuzz_harness(sensor_yaml_lrf SOURCE sensor_yaml_fuzz.cc)
sirvio_add_fuzz_harness(config DEPS sirvio_sim sirvio_frontend)
sirvio_add_fuzz_harness(frame_tracks)
sirvio_add_fuzz_harness(estimate_csv)
sirvio_add_fuzz_harness(tum_trajectory)
sirvio_add_fuzz_harness(dtm DEPS sirvio_sim)

# The list make fuzz runs, one name a line.
string(REPLACE ";" "\n" harness_lines "${SIRVIO_FUZZ_HARNESSES}")
file(WRITE ${CMAKE_BINARY_DIR}/fuzz_harnesses.txt "${harness_lines}\n")
