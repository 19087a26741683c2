# Project-wide warning and sanitizer flags, applied through an interface target.
add_library(mcrsim_flags INTERFACE)
target_compile_options(mcrsim_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                              -Wold-style-cast -Wcast-align -Woverloaded-virtual
                                              -Wconversion -Wno-sign-conversion)
if(MCRSIM_WERROR)
  target_compile_options(mcrsim_flags INTERFACE -Werror)
endif()
if(MCRSIM_SANITIZE)
  # GCC's flow analysis reports false "may be used uninitialized" warnings in instrumented library code
  # (std::regex, std::function) when the sanitizers are on; the uninstrumented build keeps the warning.
  target_compile_options(mcrsim_flags INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all
                                                -fno-omit-frame-pointer -g1 -Wno-maybe-uninitialized)
  target_link_options(mcrsim_flags INTERFACE -fsanitize=address,undefined)
endif()

# mcrsim_add_subsystem(name SOURCES ... DEPS ...): a static library mcrsim_<name>.
function(mcrsim_add_subsystem name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(mcrsim_${name} STATIC ${ARG_SOURCES})
  target_include_directories(mcrsim_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(mcrsim_${name} PUBLIC mcrsim_flags Eigen3::Eigen ${ARG_DEPS})
  if(MCRSIM_BUILD_PYTHON)
    # Also linked into the Python extension module; no interposition of its own functions (they inline as in
    # an executable).
    set_target_properties(mcrsim_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(mcrsim_${name} PRIVATE -fno-semantic-interposition)
    endif()
  endif()
endfunction()

# mcrsim_add_test(name SOURCES ... DEPS ...): one GoogleTest executable registered with CTest.
function(mcrsim_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE mcrsim_flags ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    MCRSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MCRSIM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()
