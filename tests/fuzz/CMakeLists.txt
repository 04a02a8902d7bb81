# The fuzz targets (fuzz_targets.hpp) as a library: the test suite replays their corpora and
# regressions through it (test_fuzz_regressions), and a GYROCAL_FUZZ build (clang) links each
# into a libFuzzer executable fuzz_<target> (scripts/fuzz runs them).
add_library(gyrocal_fuzz_targets STATIC
  fuzz_support.cpp
  fuzz_formats.cpp
  fuzz_sources.cpp
  fuzz_hid.cpp
  fuzz_logs.cpp
  fuzz_segments.cpp
)
target_link_libraries(gyrocal_fuzz_targets PUBLIC gyrocal_app)

if(GYROCAL_FUZZ)
  foreach(target csv_file csv_row column_map noise_log rate_log_parts plan_toml session_json source_spec serial_line
                 hid_descriptor hid_reports vendor_layout hex_text ulog ros1_bag mcap segments_file
                 step_finder)
    add_executable(fuzz_${target} libfuzzer_main.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE GYROCAL_FUZZ_TARGET=${target})
    target_link_libraries(fuzz_${target} PRIVATE gyrocal_fuzz_targets)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
