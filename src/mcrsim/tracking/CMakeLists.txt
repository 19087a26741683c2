find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio imgcodecs)
mcrsim_add_subsystem(tracking
  SOURCES run_recording.cpp top_view_renderer.cpp marker_tracker.cpp phantom_layer.cpp
  DEPS mcrsim_core mcrsim_analysis mcrsim_contact mcrsim_anatomy mcrsim_scene ${OpenCV_LIBS})
