mcrsim_add_test(test_web SOURCES test_protocol.cpp test_static_files.cpp test_pacing.cpp test_session.cpp test_server.cpp
                DEPS mcrsim_web)
add_dependencies(test_web mcrsim_cli)
target_compile_definitions(test_web PRIVATE MCRSIM_CLI="$<TARGET_FILE:mcrsim_cli>")

# The page in a real browser: headless Debian chromium driven by playwright-core (skips without node, the
# bundled page or chromium).
add_test(NAME web_page_in_chromium
         COMMAND ${CMAKE_COMMAND} -E env "NODE_PATH=${MCRSIM_NODE_MODULES}" "MCRSIM_CLI=$<TARGET_FILE:mcrsim_cli>"
                 "MCRSIM_SCENE=${PROJECT_SOURCE_DIR}/scenes/aortic_arch_medium.yaml"
                 "MCRSIM_SCREENSHOT=${CMAKE_CURRENT_BINARY_DIR}/serve.png"
                 ${PROJECT_SOURCE_DIR}/tests/web/page_test.sh)
set_tests_properties(web_page_in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
