# The Python package `mcrsim`: the pybind11 extension `_mcrsim` and the pure-Python modules, assembled in
# ${PROJECT_BINARY_DIR}/python/mcrsim so that `PYTHONPATH=build/python python3 -c "import mcrsim"` works.
set(MCRSIM_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
set(package_dir ${MCRSIM_PYTHON_DIR}/mcrsim)

# Visibility and optimisation as for the rest of the build (NO_EXTRAS: no link-time optimisation, no strip).
pybind11_add_module(_mcrsim MODULE NO_EXTRAS
  src/module.cpp src/scene_source.cpp src/navigation.cpp src/batch.cpp)
target_link_libraries(_mcrsim PRIVATE mcrsim::mcrsim mcrsim_flags)
set_target_properties(_mcrsim PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

# Pure-Python modules and the shipped scenes (the environments' default), copied into the package.
file(GLOB_RECURSE python_sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/mcrsim
     ${CMAKE_CURRENT_SOURCE_DIR}/mcrsim/*.py)
file(GLOB scene_files CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/scenes
     ${PROJECT_SOURCE_DIR}/scenes/*.yaml ${PROJECT_SOURCE_DIR}/scenes/*.csv)
set(copied)
foreach(f IN LISTS python_sources)
  add_custom_command(OUTPUT ${package_dir}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/mcrsim/${f} ${package_dir}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mcrsim/${f})
  list(APPEND copied ${package_dir}/${f})
endforeach()
foreach(f IN LISTS scene_files)
  add_custom_command(OUTPUT ${package_dir}/scenes/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/scenes/${f} ${package_dir}/scenes/${f}
    DEPENDS ${PROJECT_SOURCE_DIR}/scenes/${f})
  list(APPEND copied ${package_dir}/scenes/${f})
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/_version.py.in "__version__ = \"@PROJECT_VERSION@\"\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/_version.py.in ${package_dir}/_version.py @ONLY)
add_custom_target(mcrsim_python ALL DEPENDS ${copied})
add_dependencies(_mcrsim mcrsim_python)

# `cmake --install` puts the package in lib/pythonX.Y/dist-packages under the prefix (Debian's name, on its
# interpreter's path for /usr/local), or site-packages for other interpreters.
if(NOT DEFINED MCRSIM_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python_EXECUTABLE} -c
    "import sys; d = 'dist' if any(p.endswith('dist-packages') for p in sys.path) else 'site'; print('lib/python%d.%d/%s-packages' % (*sys.version_info[:2], d))"
    OUTPUT_VARIABLE python_platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(MCRSIM_PYTHON_INSTALL_DIR ${python_platlib} CACHE PATH "Where `cmake --install` puts the mcrsim package")
endif()
install(DIRECTORY ${package_dir} DESTINATION ${MCRSIM_PYTHON_INSTALL_DIR}
        PATTERN "__pycache__" EXCLUDE)

# pytest suites, one CTest test per file; skipped (exit 77) with a message where pytest is missing.
if(MCRSIM_BUILD_TESTS)
  file(GLOB suites CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(suite IN LISTS suites)
    get_filename_component(name ${suite} NAME_WE)
    add_test(NAME python_${name}
             COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_pytest.py -q -p no:cacheprovider ${suite})
    set_tests_properties(python_${name} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${MCRSIM_PYTHON_DIR};MCRSIM_CLI=$<TARGET_FILE:mcrsim_cli>;MCRSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1"
      SKIP_RETURN_CODE 77 TIMEOUT 600)
  endforeach()
endif()
