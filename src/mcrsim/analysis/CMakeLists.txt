mcrsim_add_subsystem(analysis
  SOURCES tip_series.cpp resample.cpp tip_comparison.cpp comparison_plot.cpp
  DEPS mcrsim_core nlohmann_json::nlohmann_json)
target_compile_definitions(mcrsim_analysis PRIVATE
  MCRSIM_PLOT_COMPARE_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_compare.py")

# Parameter identification replays the simulation, which itself reads its inputs through mcrsim_analysis,
# so it is a library of its own above both.
if(TARGET mcrsim_sim)
  find_package(Ceres REQUIRED)
  find_package(Threads REQUIRED)
  mcrsim_add_subsystem(identify SOURCES identify.cpp
    DEPS mcrsim_analysis mcrsim_sim mcrsim_scene Ceres::ceres Threads::Threads nlohmann_json::nlohmann_json)
  target_link_libraries(mcrsim INTERFACE mcrsim_identify)
endif()
