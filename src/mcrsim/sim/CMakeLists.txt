mcrsim_add_subsystem(sim
  SOURCES inputs.cpp simulation.cpp recorder.cpp
  DEPS mcrsim_core mcrsim_field mcrsim_rod mcrsim_scene mcrsim_analysis nlohmann_json::nlohmann_json fmt::fmt)
