# Tests of the `mcrsim` program's command line itself.
if(TARGET mcrsim_cli)
  mcrsim_add_test(test_cli_numbers SOURCES test_cli_numbers.cpp)
  target_compile_definitions(test_cli_numbers PRIVATE MCRSIM_CLI="$<TARGET_FILE:mcrsim_cli>")
  add_dependencies(test_cli_numbers mcrsim_cli)
  mcrsim_add_test(test_cli_emns SOURCES test_cli_emns.cpp)
  target_compile_definitions(test_cli_emns PRIVATE MCRSIM_CLI="$<TARGET_FILE:mcrsim_cli>")
  add_dependencies(test_cli_emns mcrsim_cli)
endif()
