mcrsim_add_test(test_field
  SOURCES test_mpem.cpp test_coils.cpp test_currents.cpp test_emns.cpp test_calibration_fit.cpp test_field_io.cpp
    test_field_control.cpp
  DEPS mcrsim_field)
