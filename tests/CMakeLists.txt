# One test executable per subsystem, mirroring src/mcrsim/.
foreach(sub core field rod contact anatomy scene sim analysis tracking apps)
  if(MCRSIM_ONLY AND NOT sub IN_LIST MCRSIM_ONLY)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
