# mcrsim serve: the server library (web/server) and the page (web/page), bundled into the build folder.
find_package(Boost 1.74 REQUIRED COMPONENTS system)
find_package(Threads REQUIRED)

add_library(mcrsim_web STATIC
  server/protocol.cpp server/static_files.cpp server/session_record.cpp server/training_session.cpp server/server.cpp)
target_include_directories(mcrsim_web PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/server)
target_link_libraries(mcrsim_web PUBLIC mcrsim_flags mcrsim::mcrsim nlohmann_json::nlohmann_json fmt::fmt
                                        Boost::headers Boost::system Threads::Threads)

# The page: npm ci from the lock file (three, esbuild), then esbuild bundles web/page into build/web/page.
# Without node and npm the server still runs (the WebSocket works; / says the page was not built).
set(MCRSIM_PAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/page CACHE INTERNAL "The bundled page served by mcrsim serve")
find_program(MCRSIM_NODE node)
find_program(MCRSIM_NPM npm)
if(MCRSIM_NODE AND MCRSIM_NPM)
  set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
  set(npm_stamp ${npm_dir}/node_modules/.package-lock.json)
  add_custom_command(
    OUTPUT ${npm_stamp}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${npm_dir}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${npm_dir}
    COMMAND ${MCRSIM_NPM} ci --no-audit --no-fund --loglevel=error
    WORKING_DIRECTORY ${npm_dir}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
    COMMENT "npm ci (three, esbuild, playwright-core from the lock file)")
  file(GLOB page_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page/*)
  add_custom_command(
    OUTPUT ${MCRSIM_PAGE_DIR}/main.js ${MCRSIM_PAGE_DIR}/index.html
    COMMAND ${CMAKE_COMMAND} -E make_directory ${MCRSIM_PAGE_DIR}
    COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${npm_dir}/node_modules
            ${npm_dir}/node_modules/.bin/esbuild ${CMAKE_CURRENT_SOURCE_DIR}/page/main.js --bundle --format=esm --minify
            --log-level=warning --outfile=${MCRSIM_PAGE_DIR}/main.js
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/page/index.html ${CMAKE_CURRENT_SOURCE_DIR}/page/style.css ${MCRSIM_PAGE_DIR}
    DEPENDS ${npm_stamp} ${page_sources}
    COMMENT "Bundling the page (esbuild)")
  add_custom_target(mcrsim_page ALL DEPENDS ${MCRSIM_PAGE_DIR}/main.js ${MCRSIM_PAGE_DIR}/index.html)
  set(MCRSIM_NODE_MODULES ${npm_dir}/node_modules CACHE INTERNAL "node_modules of the page build (playwright-core)")
else()
  message(STATUS "node or npm not found: the page of mcrsim serve is not built")
  set(MCRSIM_NODE_MODULES "" CACHE INTERNAL "")
endif()
