mcrsim_add_test(test_contact
  SOURCES test_mesh_io.cpp test_collision_mesh.cpp test_swept_check.cpp test_friction_solver.cpp test_contact_jacobian.cpp
  DEPS mcrsim_contact)
