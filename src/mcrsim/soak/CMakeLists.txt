find_package(Threads REQUIRED)
mcrsim_add_subsystem(soak
  SOURCES checks.cpp random_inputs.cpp random_vessel.cpp episode.cpp soak.cpp
  DEPS mcrsim_sim mcrsim_scene mcrsim_contact mcrsim_anatomy yaml-cpp nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)
