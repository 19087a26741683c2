mcrsim_add_test(test_sim SOURCES test_inputs.cpp test_contact_physics.cpp test_contact_scenarios.cpp DEPS mcrsim_sim)
