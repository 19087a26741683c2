# Every bench_<name>.cpp is one Google Benchmark program.
file(GLOB MCRSIM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS MCRSIM_BENCH_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mcrsim_flags mcrsim::mcrsim benchmark::benchmark benchmark::benchmark_main)
endforeach()
