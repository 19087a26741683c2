mcrsim_add_subsystem(field
  SOURCES magnetic_field.cpp emns_factory.cpp actuation.cpp mpem.cpp dipole.cpp elliptic.cpp coils.cpp currents.cpp
          current_driven_emns.cpp permanent_magnets.cpp field_grid.cpp field_io.cpp calibration_fit.cpp
  DEPS mcrsim_core Ceres::ceres)
