mcrsim_add_subsystem(scene
  SOURCES scene.cpp scene_overrides.cpp presets.cpp environment.cpp environment_check.cpp
  DEPS mcrsim_core mcrsim_field mcrsim_rod mcrsim_contact mcrsim_anatomy)
