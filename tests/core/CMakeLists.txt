mcrsim_add_test(test_core
  SOURCES test_so3.cpp test_yaml_reader.cpp test_numeric_csv.cpp test_parallel_for.cpp
  DEPS mcrsim_core)
