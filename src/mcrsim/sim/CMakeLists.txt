mcrsim_add_subsystem(sim
  SOURCES inputs.cpp simulation.cpp recorder.cpp run.cpp sweep.cpp vtk_export.cpp autopilot.cpp diagnosis.cpp
  DEPS mcrsim_core mcrsim_field mcrsim_rod mcrsim_contact mcrsim_anatomy mcrsim_scene mcrsim_analysis nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(mcrsim_sim PRIVATE MCRSIM_PLOT_SWEEP_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_sweep.py")
