mcrsim_add_subsystem(field
  SOURCES magnetic_field.cpp emns_factory.cpp
  DEPS mcrsim_core)
