mcrsim_add_subsystem(core
  SOURCES error.cpp so3.cpp yaml_reader.cpp numeric_csv.cpp
  DEPS yaml-cpp)
