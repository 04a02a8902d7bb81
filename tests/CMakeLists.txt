find_package(GTest REQUIRED)
include(GoogleTest)
# The sanitizer build checks memory, not statistics: its Monte Carlo tests draw a smoke set
# (tests/support/smoke_set.hpp).
add_compile_definitions(GYROCAL_SANITIZED=$<BOOL:${GYROCAL_SANITIZE}>)

# Unit tests, laid out as the sources are: tests/core, tests/io, tests/app.
set(GYROCAL_UNIT_TESTS
  core/test_accel_fit
  core/test_allan
  core/test_axis_geometry
  core/test_capture_stats
  core/test_checks
  core/test_conventions
  core/test_distributions
  core/test_error_model
  core/test_fit
  core/test_g_sensitivity
  core/test_mag_fit
  core/test_model
  core/test_noise_terms
  core/test_parameter_change
  core/test_placement_watch
  core/test_plan_advisor
  core/test_accel_advisor
  core/test_reference_rate
  core/test_sensor_fits
  core/test_static_window
  core/test_step_finder
  core/test_sample_timing
  core/test_spectrum
  core/test_stamp_retimer
  core/test_uncertainty
  io/test_chunk_pipeline
  io/test_csv
  io/test_file_window
  io/test_hid
  io/test_hid_source
  io/test_history_db
  io/test_mcap
  io/test_mcap_writer
  io/test_plan_file
  io/test_ros1_bag
  io/test_rosbag2_sqlite
  io/test_rate_log
  io/test_serial
  io/test_session_store
  io/test_sim_source
  io/test_source_spec
  io/test_target_exports
  io/test_ulog
  app/test_default_plan
  app/test_sim_presets
  app/test_step_capture
  app/test_wizard
)
foreach(path ${GYROCAL_UNIT_TESTS})
  get_filename_component(name ${path} NAME)
  add_executable(${name} ${path}.cpp)
  target_link_libraries(${name} PRIVATE gyrocal_app GTest::gtest_main)
  # A calibration history of the tests' own, not the user's (docs/history.md).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "XDG_DATA_HOME=${CMAKE_BINARY_DIR}/test-data-home")
endforeach()
# The real logs beside the project (README-sources.md there), read where they are.
foreach(name test_ulog test_ros1_bag test_mcap test_mcap_writer test_rosbag2_sqlite)
  target_compile_definitions(${name} PRIVATE
    GYROCAL_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
endforeach()

# End-to-end tests (tests/e2e): the real binary and, for the header, the real C and C++
# compilers.
# The LD_PRELOAD shim that makes chosen system calls fail (test_faults).
add_library(gyrocal_fault_shim SHARED tools/fault_shim.c)
target_link_libraries(gyrocal_fault_shim PRIVATE ${CMAKE_DL_LIBS})
# The shim intercepts the C library's calls: built without the sanitizers' runtime.
target_compile_options(gyrocal_fault_shim PRIVATE -fno-sanitize=all)
target_link_options(gyrocal_fault_shim PRIVATE -fno-sanitize=all)

foreach(name test_cli test_c_header test_device_cli test_export_cli test_faults test_history_cli test_log_session test_noise_cli test_report
             test_sensor_cli test_wizard_tmux)
  add_executable(${name} e2e/${name}.cpp)
  target_link_libraries(${name} PRIVATE gyrocal_app GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    GYROCAL_BINARY="$<TARGET_FILE:gyrocal>"
    GYROCAL_C_COMPILER="${CMAKE_C_COMPILER}"
    GYROCAL_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
    GYROCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GYROCAL_FAULT_SHIM="$<TARGET_FILE:gyrocal_fault_shim>")
  add_dependencies(${name} gyrocal gyrocal_fault_shim)
  # A calibration history of the tests' own, not the user's (docs/history.md).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
                       ENVIRONMENT "XDG_DATA_HOME=${CMAKE_BINARY_DIR}/test-data-home")
endforeach()

# Every fuzz target over its corpus and every crash a fuzzer ever found (tests/fuzz/).
add_subdirectory(fuzz)
add_executable(test_fuzz_regressions fuzz/test_fuzz_regressions.cpp)
target_link_libraries(test_fuzz_regressions PRIVATE gyrocal_fuzz_targets GTest::gtest_main)
target_compile_definitions(test_fuzz_regressions PRIVATE
  GYROCAL_FUZZ_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz")
gtest_discover_tests(test_fuzz_regressions DISCOVERY_TIMEOUT 60)

# The layout: every room includes only what its README.md allows (tests/tools/check_layout.py).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layout.RoomsIncludeOnlyWhatTheirReadmeAllows
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/tools/check_layout.py
                 ${PROJECT_SOURCE_DIR})
# docs/cli.md's synopses hold every command's options, as its --help lists them.
add_test(NAME Docs.CliSynopsesListEveryOptionOfEachCommand
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/tools/check_cli_docs.py
                 $<TARGET_FILE:gyrocal> ${PROJECT_SOURCE_DIR}/docs/cli.md)
# docs/json.md's keys are the fit document's, as `run --json` prints it.
add_test(NAME Docs.JsonReferenceNamesEveryKeyOfTheFitDocument
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/tools/check_json_docs.py
                 $<TARGET_FILE:gyrocal> ${PROJECT_SOURCE_DIR}/docs/json.md
                 ${CMAKE_CURRENT_BINARY_DIR})
