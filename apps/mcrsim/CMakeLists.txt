file(GLOB MCRSIM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mcrsim_cli ${MCRSIM_APP_SOURCES})
set_target_properties(mcrsim_cli PROPERTIES OUTPUT_NAME mcrsim)
target_link_libraries(mcrsim_cli PRIVATE mcrsim_flags mcrsim::mcrsim CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
