# Ceres (calibration fitting in field/, parameter identification in identify/).
find_package(Ceres REQUIRED)
if(MCRSIM_SANITIZE)
  # Debian's Ceres target is the static libceres.a, built without the sanitizers. Its copies of Eigen's inline
  # allocation functions (plain malloc, as Eigen allocates without AddressSanitizer) get linked in place of the
  # instrumented code's, whose inlined frees expect Eigen's own aligned allocation under AddressSanitizer: a
  # heap-buffer-overflow report on such a free. The shared libceres keeps its copies to itself.
  find_library(MCRSIM_CERES_SHARED NAMES libceres.so.3 libceres.so NAMES_PER_DIR)
  if(MCRSIM_CERES_SHARED)
    set_target_properties(Ceres::ceres PROPERTIES IMPORTED_LOCATION_RELEASE "${MCRSIM_CERES_SHARED}"
                                                  IMPORTED_LOCATION "${MCRSIM_CERES_SHARED}")
  endif()
endif()
