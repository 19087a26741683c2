# One test executable per subsystem, mirroring src/mcrsim/.
foreach(sub core field rod contact anatomy scene sim analysis tracking apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
