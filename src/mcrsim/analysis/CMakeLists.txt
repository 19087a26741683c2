mcrsim_add_subsystem(analysis
  SOURCES tip_series.cpp resample.cpp tip_comparison.cpp comparison_plot.cpp
  DEPS mcrsim_core nlohmann_json::nlohmann_json)
target_compile_definitions(mcrsim_analysis PRIVATE
  MCRSIM_PLOT_COMPARE_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_compare.py")
