# Sweeps and identifications under a real `mpirun` on this machine, compared with one-process runs. Each case
# is skipped (with the reason) when mpirun is missing or the build has no MPI.
if(NOT TARGET mcrsim_cli)
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(MCRSIM_MPIRUN NAMES mpirun mpiexec)
if(NOT MCRSIM_MPIRUN)
  set(MCRSIM_MPIRUN "")
endif()
foreach(case sweep_equals_serial shards_merge_to_one_run identify_equals_serial dead_rank_fails_the_job)
  add_test(NAME mpi.${case}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi.py ${case}
            --mcrsim $<TARGET_FILE:mcrsim_cli> --mpirun "${MCRSIM_MPIRUN}" --with-mpi "${MCRSIM_WITH_MPI}")
  set_tests_properties(mpi.${case} PROPERTIES TIMEOUT 150 SKIP_RETURN_CODE 77 LABELS mpi)
endforeach()
