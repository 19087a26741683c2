mcrsim_add_test(test_scene SOURCES test_scene.cpp DEPS mcrsim_scene)
