mcrsim_add_subsystem(sim
  SOURCES inputs.cpp simulation.cpp recorder.cpp run.cpp vtk_export.cpp field_export.cpp autopilot.cpp snapshot.cpp diagnosis.cpp
  DEPS mcrsim_core mcrsim_field mcrsim_rod mcrsim_contact mcrsim_anatomy mcrsim_scene nlohmann_json::nlohmann_json fmt::fmt)
