mcrsim_add_test(test_sim SOURCES test_inputs.cpp test_contact_physics.cpp DEPS mcrsim_sim)
