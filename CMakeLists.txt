cmake_minimum_required(VERSION 3.22)
project(gyrocal VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(GYROCAL_WERROR "Treat compiler warnings as errors" OFF)
option(GYROCAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GYROCAL_TESTS "Build the test suite" ON)
option(GYROCAL_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(GYROCAL_WERROR)
  add_compile_options(-Werror)
endif()
option(GYROCAL_FUZZ "Build the libFuzzer targets (clang) instead of the tests" OFF)
if(GYROCAL_SANITIZE OR GYROCAL_FUZZ)
  # The sanitizers see an overflow between objects; the library's own checks (operator[] of
  # vector, array, span, string) see one inside an object too.
  add_compile_definitions(_GLIBCXX_ASSERTIONS)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GYROCAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GYROCAL_FUZZ needs clang (libFuzzer): CXX=clang++-14 CC=clang-14")
  endif()
  # Assertions on (nlohmann::json's among them: a const operator[] on a missing key).
  add_compile_options(-fsanitize=fuzzer-no-link -UNDEBUG)
  set(GYROCAL_TESTS OFF)
  set(GYROCAL_BENCH OFF)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
pkg_check_modules(NCURSESW REQUIRED IMPORTED_TARGET ncursesw)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
find_package(tomlplusplus 3 REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# The logs other tools write: a ROS 1 bag's chunks are bz2 or lz4, an MCAP's zstd or lz4
# (docs/logs.md).
find_package(BZip2 REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)  # an MCAP chunk's CRC-32
# rosbag2's sqlite3 storage (ROS 2 bags before Iron).
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
# FFTW's thread-safe planner (fftw_make_planner_thread_safe) lives in its threads library.
find_library(FFTW3_THREADS_LIBRARY fftw3_threads REQUIRED)
find_package(Threads REQUIRED)

# core: the mathematics. Pure: Eigen, NLopt and FFTW only, no files, terminal, clock or globals.
add_library(gyrocal_core STATIC
  core/base/check.cpp
  core/base/distributions.cpp
  core/checks/capture_stats.cpp
  core/checks/line_free_mean.cpp
  core/checks/placement_watch.cpp
  core/checks/pose_check.cpp
  core/segment/motion_windows.cpp
  core/segment/step_finder.cpp
  core/segment/stretches.cpp
  core/checks/reference_rate.cpp
  core/checks/resolution_check.cpp
  core/checks/rpm_check.cpp
  core/checks/static_window.cpp
  core/checks/session_knowledge.cpp
  core/checks/step_monitor.cpp
  core/conventions/matrix_factors.cpp
  core/conventions/partial_correction.cpp
  core/design/accel_advisor.cpp
  core/design/plan_advisor.cpp
  core/design/sequential_information.cpp
  core/dsp/decimator.cpp
  core/dsp/real_fft.cpp
  core/dsp/spectrum.cpp
  core/fit/accel_fit.cpp
  core/fit/bias_drift.cpp
  core/fit/dense_reml.cpp
  core/fit/error_model.cpp
  core/fit/fit.cpp
  core/fit/fit_types.cpp
  core/fit/gyro_covariance.cpp
  core/fit/gyro_left_out.cpp
  core/fit/gyro_p_value.cpp
  core/fit/gyro_system.cpp
  core/fit/fit_nlopt.cpp
  core/fit/g_sensitivity.cpp
  core/fit/tilt_draw.cpp
  core/fit/identifiability.cpp
  core/fit/levenberg.cpp
  core/fit/mag_fit.cpp
  core/fit/sensor_fits.cpp
  core/fit/observations.cpp
  core/fit/variance_component.cpp
  core/fit/verdict.cpp
  core/history/parameter_change.cpp
  core/model/axis.cpp
  core/model/geometry.cpp
  core/model/model.cpp
  core/model/plan.cpp
  core/noise/allan.cpp
  core/noise/allan_covariance.cpp
  core/noise/noise_terms.cpp
  core/noise/motion.cpp
  core/timing/sample_timing.cpp
  core/timing/stamp_retimer.cpp
)
target_include_directories(gyrocal_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The Allan sums are the same bits with and without vector units: no multiply-add fused where a
# CPU has it (core/noise/allan.cpp).
set_source_files_properties(core/noise/allan.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_link_libraries(gyrocal_core PUBLIC Eigen3::Eigen NLopt::nlopt ${FFTW3_THREADS_LIBRARY}
                      PkgConfig::FFTW3 Threads::Threads)

# io: sources, session storage, file formats and exporters.
add_library(gyrocal_io STATIC
  io/export/ardupilot_params.cpp
  io/export/c_header.cpp
  io/export/dropped_terms.cpp
  io/export/imucal_json.cpp
  io/export/noise_export.cpp
  io/export/openvins_yaml.cpp
  io/export/px4_params.cpp
  io/export/target_calibration.cpp
  io/files/atomic_file.cpp
  io/files/content_hash.cpp
  io/files/file_window.cpp
  io/files/huge_pages.cpp
  io/history/history_db.cpp
  io/formats/column_map.cpp
  io/formats/csv_parts.cpp
  io/formats/csv_reader.cpp
  io/formats/csv_writer.cpp
  io/formats/plain_row.cpp
  io/formats/plan_file.cpp
  io/formats/rate_log.cpp
  io/formats/segments_file.cpp
  io/hid/hex_text.cpp
  io/hid/hid_layout.cpp
  io/hid/hidapi_device.cpp
  io/hid/report_descriptor.cpp
  io/hid/vendor_layout.cpp
  io/logs/chunk_compression.cpp
  io/logs/chunk_pipeline.cpp
  io/logs/log_file.cpp
  io/logs/log_recording.cpp
  io/logs/mcap.cpp
  io/logs/mcap_writer.cpp
  io/logs/ros1_bag.cpp
  io/logs/rosbag2_sqlite.cpp
  io/logs/ros_messages.cpp
  io/logs/ulog.cpp
  io/logs/ulog_imu.cpp
  io/report/gnuplot.cpp
  io/serial/line_format.cpp
  io/serial/serial_port.cpp
  io/session/fit_record.cpp
  io/session/session_store.cpp
  io/session/sensor_inputs.cpp
  io/session/sensor_record.cpp
  io/sources/hid_source.cpp
  io/sources/log_source.cpp
  io/sources/replay_source.cpp
  io/sources/serial_source.cpp
  io/sources/sim_config.cpp
  io/sources/sim_presets.cpp
  io/sources/sim_source.cpp
  io/sources/source.cpp
  io/sources/source_spec.cpp
)
target_link_libraries(gyrocal_io PUBLIC gyrocal_core nlohmann_json::nlohmann_json fmt::fmt
  tomlplusplus::tomlplusplus PkgConfig::HIDAPI PkgConfig::SERIALPORT PkgConfig::XXHASH
  BZip2::BZip2 PkgConfig::LZ4 PkgConfig::ZSTD ZLIB::ZLIB PkgConfig::SQLITE3)
target_compile_definitions(gyrocal_io PUBLIC GYROCAL_VERSION="${PROJECT_VERSION}")

# app: composition (procedure, commands); main.cpp only calls into it.
add_library(gyrocal_app STATIC
  app/cli/cli.cpp
  app/commands/capture_commands.cpp
  app/commands/device_commands.cpp
  app/commands/fit_commands.cpp
  app/commands/fit_output.cpp
  app/commands/history_command.cpp
  app/commands/noise_command.cpp
  app/commands/plan_commands.cpp
  app/commands/report_command.cpp
  app/commands/run_command.cpp
  app/commands/wizard_command.cpp
  app/exit/exit_code.cpp
  app/exit/interrupt.cpp
  app/procedure/export.cpp
  app/procedure/history_changes.cpp
  app/procedure/history_record.cpp
  app/procedure/target_export.cpp
  app/procedure/noise_analysis.cpp
  app/procedure/plan_advice.cpp
  app/procedure/procedure.cpp
  app/procedure/step_capture.cpp
  app/procedure/text_report.cpp
  app/report/report.cpp
  app/report/report_plots.cpp
  app/wizard/capture_screen.cpp
  app/wizard/device_watch.cpp
  app/wizard/failed_screen.cpp
  app/wizard/ncurses_terminal.cpp
  app/wizard/place_screen.cpp
  app/wizard/results_screen.cpp
  app/wizard/scrolling.cpp
  app/wizard/start_screen.cpp
  app/wizard/wizard.cpp
  app/wizard/wizard_state.cpp
  app/wizard/wizard_view.cpp
)
target_link_libraries(gyrocal_app PUBLIC gyrocal_io CLI11::CLI11 PkgConfig::NCURSESW)

add_executable(gyrocal app/cli/main.cpp)
target_link_libraries(gyrocal PRIVATE gyrocal_app)

if(GYROCAL_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(GYROCAL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(GYROCAL_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
