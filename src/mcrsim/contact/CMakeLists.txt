find_package(assimp REQUIRED)
mcrsim_add_subsystem(contact
  SOURCES mesh_io.cpp mesh_check.cpp aabb_tree.cpp collision_mesh.cpp field_proximity.cpp contact_jacobian.cpp swept_check.cpp friction_solver.cpp rod_contact.cpp
  DEPS mcrsim_core mcrsim_rod assimp::assimp)
