mcrsim_add_subsystem(rod
  SOURCES instrument.cpp rod_state.cpp block_tridiagonal.cpp backward_euler.cpp
          forces/cosserat_element.cpp forces/magnetic_dipole.cpp
          forces/cosserat_element_reference.cpp block_tridiagonal_reference.cpp
  DEPS mcrsim_core mcrsim_field)
# The four-lane kernels (core/lanes.hpp) pass 32-byte vectors between always-inlined functions; GCC's note that
# such a call would change the ABI without AVX is moot there and cannot be silenced by a pragma.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(mcrsim_rod PRIVATE -Wno-psabi)
endif()
