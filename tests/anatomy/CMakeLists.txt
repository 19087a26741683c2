find_package(assimp REQUIRED)
mcrsim_add_test(test_anatomy
  SOURCES test_centerline.cpp test_polygonise.cpp test_anatomies.cpp test_export.cpp mesh_checks.cpp
  DEPS mcrsim_anatomy assimp::assimp)
