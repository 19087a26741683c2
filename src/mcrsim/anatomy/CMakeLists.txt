# OpenVDB (volumeToMesh) (Debian's libopenvdb-dev) polygonises the implicit lumen; its FindOpenVDB module ships with it.
list(APPEND CMAKE_MODULE_PATH /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB /usr/lib/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(assimp REQUIRED)
# CGAL (libcgal-dev, header-only) triangulates the floor and lid of the planar phantoms.
find_package(CGAL REQUIRED)
mcrsim_add_subsystem(anatomy
  SOURCES centerline.cpp implicit.cpp polygonise.cpp planar_mesh.cpp anatomy.cpp mesh_export.cpp
  DEPS mcrsim_core assimp::assimp fmt::fmt)
target_link_libraries(mcrsim_anatomy PRIVATE OpenVDB::openvdb CGAL::CGAL)
