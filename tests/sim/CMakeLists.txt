mcrsim_add_test(test_sim SOURCES test_inputs.cpp DEPS mcrsim_sim)
