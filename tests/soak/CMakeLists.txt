mcrsim_add_test(test_soak SOURCES test_checks.cpp test_soak_runs.cpp DEPS mcrsim_soak)

# The command-line tests run the `mcrsim` program itself.
if(TARGET mcrsim_cli)
  mcrsim_add_test(test_soak_cli SOURCES test_soak_cli.cpp DEPS mcrsim_soak nlohmann_json::nlohmann_json)
  target_compile_definitions(test_soak_cli PRIVATE MCRSIM_CLI="$<TARGET_FILE:mcrsim_cli>")
  add_dependencies(test_soak_cli mcrsim_cli)
endif()
