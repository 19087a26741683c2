mcrsim_add_test(test_sim SOURCES test_inputs.cpp test_contact_physics.cpp test_contact_scenarios.cpp test_shipped_scenarios.cpp
  test_replay.cpp test_snapshot.cpp test_contact_closed_forms.cpp test_contact_records.cpp test_emns_runs.cpp DEPS mcrsim_sim)
