# asbuilt_studio: the browser modeller's HTTP server (README.md here). cpp-httplib (Debian
# libcpp-httplib-dev, a library with its header) stays inside studio_server.cpp.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
add_library(asbuilt_studio STATIC studio_api.cpp studio_edit_routes.cpp studio_image_routes.cpp
                               studio_job_routes.cpp studio_jobs.cpp studio_mesh.cpp
                               studio_model_routes.cpp studio_fit_routes.cpp studio_request.cpp studio_state.cpp
                               studio_server.cpp)
target_link_libraries(asbuilt_studio
  PUBLIC asbuilt_server
  PRIVATE asbuilt_cli_calls asbuilt_job_table asbuilt_mesh PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
          Threads::Threads asbuilt_warnings)

# The page: tools/studio/web's sources bundled by esbuild (from `npm ci` there, which tools/setup
# runs) into the build directory, which `asbuilt studio` serves by default. Without node_modules
# the page is not built (the API still is) and the browser test is not registered.
set(STUDIO_WEB_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(ASBUILT_STUDIO_WEB_DIR ${CMAKE_BINARY_DIR}/studio-web CACHE INTERNAL "the bundled page")
set(STUDIO_ESBUILD ${STUDIO_WEB_SOURCE}/node_modules/.bin/esbuild)
if(EXISTS ${STUDIO_ESBUILD})
  file(GLOB STUDIO_WEB_SOURCES CONFIGURE_DEPENDS ${STUDIO_WEB_SOURCE}/src/*.js)
  add_custom_command(
    OUTPUT ${ASBUILT_STUDIO_WEB_DIR}/studio.js ${ASBUILT_STUDIO_WEB_DIR}/index.html
           ${ASBUILT_STUDIO_WEB_DIR}/studio.css
    COMMAND ${CMAKE_COMMAND} -E make_directory ${ASBUILT_STUDIO_WEB_DIR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${ASBUILT_STUDIO_WEB_DIR}/chunks
    # Split: the 3D view (three.js, most of the bundle) is a chunk the page loads when the view
    # is first opened, so the first image waits for the map's code only; es2022 keeps class fields
    # (no helper shared by both, which would be a chunk the page fetches before it starts).
    COMMAND ${STUDIO_ESBUILD} ${STUDIO_WEB_SOURCE}/src/main.js --bundle --minify --sourcemap
            --format=esm --target=es2022 --log-level=warning --splitting
            --outdir=${ASBUILT_STUDIO_WEB_DIR} --entry-names=studio
            --chunk-names=chunks/[name]-[hash]
    COMMAND ${CMAKE_COMMAND} -E copy ${STUDIO_WEB_SOURCE}/index.html
            ${STUDIO_WEB_SOURCE}/studio.css
            ${STUDIO_WEB_SOURCE}/node_modules/ol/ol.css ${ASBUILT_STUDIO_WEB_DIR}/
    DEPENDS ${STUDIO_WEB_SOURCES} ${STUDIO_WEB_SOURCE}/index.html ${STUDIO_WEB_SOURCE}/studio.css
            ${STUDIO_WEB_SOURCE}/package-lock.json
    COMMENT "Bundling the studio page with esbuild"
    VERBATIM)
  add_custom_target(asbuilt_studio_web ALL DEPENDS ${ASBUILT_STUDIO_WEB_DIR}/studio.js)
  set(ASBUILT_STUDIO_WEB_BUILT ON CACHE INTERNAL "the page is bundled")
else()
  message(STATUS "studio: ${STUDIO_ESBUILD} missing (run 'npm ci' in tools/studio/web, or "
                 "tools/setup): the page is not bundled")
  set(ASBUILT_STUDIO_WEB_BUILT OFF CACHE INTERNAL "the page is bundled")
endif()
