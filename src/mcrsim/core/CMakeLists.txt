# oneTBB (Debian's libtbb-dev, which OpenVDB already pulls in) runs parallel_for; it stays out of the headers.
find_package(TBB REQUIRED)
mcrsim_add_subsystem(core
  SOURCES error.cpp so3.cpp yaml_reader.cpp numeric_csv.cpp parallel_for.cpp
  DEPS yaml-cpp)
target_link_libraries(mcrsim_core PRIVATE TBB::tbb)
