find_package(tinyxml2 REQUIRED)
mcrsim_add_test(test_sweep
  SOURCES test_overrides.cpp test_sweep.cpp test_vtk_export.cpp test_shards.cpp
  DEPS mcrsim_sweep mcrsim_sim mcrsim_scene tinyxml2::tinyxml2)
