mcrsim_add_test(test_scene SOURCES test_scene.cpp test_presets.cpp DEPS mcrsim_scene)
