mcrsim_add_subsystem(scene
  SOURCES scene.cpp
  DEPS mcrsim_core mcrsim_field mcrsim_rod)
