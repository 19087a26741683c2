# MPI (Debian's libopenmpi-dev) spreads sweeps and identifications over the ranks of `mpirun`. Without it the
# library is the same interface over a single process.
set(MPI_CXX_SKIP_MPICXX ON CACHE BOOL "Use the C API of MPI from C++ (the C++ bindings are deprecated)")
find_package(MPI COMPONENTS CXX QUIET)
option(MCRSIM_WITH_MPI "Distribute sweeps and identifications over MPI ranks" ${MPI_CXX_FOUND})
if(MCRSIM_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  mcrsim_add_subsystem(cluster SOURCES task_farm.cpp task_farm_mpi.cpp DEPS mcrsim_core)
  target_link_libraries(mcrsim_cluster PRIVATE MPI::MPI_CXX)
else()
  mcrsim_add_subsystem(cluster SOURCES task_farm.cpp task_farm_serial.cpp DEPS mcrsim_core)
endif()
find_package(Threads REQUIRED)
target_link_libraries(mcrsim_cluster PUBLIC Threads::Threads)
