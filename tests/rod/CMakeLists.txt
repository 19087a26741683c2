mcrsim_add_test(test_rod
  SOURCES test_tangents.cpp test_validation.cpp
  DEPS mcrsim_rod)
