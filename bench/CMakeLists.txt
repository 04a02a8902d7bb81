foreach(name bench_allan bench_checks bench_csv bench_fit bench_run)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE gyrocal_app benchmark::benchmark benchmark::benchmark_main)
endforeach()
