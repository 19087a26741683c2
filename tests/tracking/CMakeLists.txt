mcrsim_add_test(test_tracking
  SOURCES test_render_track.cpp
  DEPS mcrsim_tracking)
