mcrsim_add_subsystem(rod
  SOURCES instrument.cpp rod_state.cpp block_tridiagonal.cpp backward_euler.cpp
          forces/cosserat_element.cpp forces/magnetic_dipole.cpp
          forces/cosserat_element_reference.cpp block_tridiagonal_reference.cpp
  DEPS mcrsim_core mcrsim_field)
