mcrsim_add_test(test_rod
  SOURCES test_tangents.cpp test_block_tridiagonal.cpp test_validation.cpp
  DEPS mcrsim_rod)
