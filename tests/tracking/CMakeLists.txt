mcrsim_add_test(test_tracking
  SOURCES test_render_track.cpp
  DEPS mcrsim_tracking)

# The command-line test runs `mcrsim render` and `mcrsim track` themselves.
if(TARGET mcrsim_cli)
  mcrsim_add_test(test_tracking_cli
    SOURCES test_render_track_cli.cpp
    DEPS mcrsim_tracking mcrsim_analysis)
  target_compile_definitions(test_tracking_cli PRIVATE MCRSIM_CLI="$<TARGET_FILE:mcrsim_cli>")
  add_dependencies(test_tracking_cli mcrsim_cli)
endif()
