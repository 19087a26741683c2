# Design sweeps: many independent runs of one scene, over threads, MPI ranks or job-array shards.
mcrsim_add_subsystem(sweep SOURCES sweep.cpp shards.cpp
  DEPS mcrsim_sim mcrsim_scene mcrsim_anatomy mcrsim_analysis mcrsim_cluster nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(mcrsim_sweep PRIVATE MCRSIM_PLOT_SWEEP_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_sweep.py")
