# Parameter identification replays the simulation for every candidate and scores it with the Table II
# comparison: a library above both, its candidates spread over threads and MPI ranks.
mcrsim_add_subsystem(identify SOURCES identify.cpp
  DEPS mcrsim_analysis mcrsim_sim mcrsim_scene mcrsim_cluster Ceres::ceres nlohmann_json::nlohmann_json)
