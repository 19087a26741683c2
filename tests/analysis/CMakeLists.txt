mcrsim_add_test(test_analysis
  SOURCES test_resample.cpp test_tip_series.cpp test_tip_comparison.cpp
  DEPS mcrsim_analysis)

# The command-line test runs the `mcrsim` program itself.
if(TARGET mcrsim_cli)
  mcrsim_add_test(test_analysis_cli
    SOURCES test_compare_cli.cpp
    DEPS mcrsim_analysis nlohmann_json::nlohmann_json)
  target_compile_definitions(test_analysis_cli PRIVATE MCRSIM_CLI="$<TARGET_FILE:mcrsim_cli>")
  add_dependencies(test_analysis_cli mcrsim_cli)
endif()
