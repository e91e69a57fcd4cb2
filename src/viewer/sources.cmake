# The viewer: src/viewer/viewer.cpp writes the page; its template is web/viewer.html with the
# esbuild bundle of web/src (three.js from node_modules, which scripts/install-deps installs with
# `npm ci`) inlined, made a C++ source at build time by cmake/embed_viewer.cmake.
find_package(TinyGLTF REQUIRED)
find_package(ZLIB REQUIRED)
target_sources(scanfit PRIVATE src/viewer/viewer.cpp ${CMAKE_BINARY_DIR}/web/viewer_page.cpp)
target_link_libraries(scanfit PRIVATE TinyGLTF::TinyGLTF ZLIB::ZLIB)
# The page is one long string literal, by design.
set_source_files_properties(${CMAKE_BINARY_DIR}/web/viewer_page.cpp PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)

set(SCANFIT_WEB_SOURCES ${PROJECT_SOURCE_DIR}/web/src/main.js ${PROJECT_SOURCE_DIR}/web/src/shaders.js)
set(SCANFIT_ESBUILD ${PROJECT_SOURCE_DIR}/node_modules/.bin/esbuild)
if(SCANFIT_VIEWER)
  if(NOT EXISTS ${SCANFIT_ESBUILD} OR NOT EXISTS ${PROJECT_SOURCE_DIR}/node_modules/three/package.json)
    message(FATAL_ERROR "The viewer's bundle needs node_modules (three, esbuild): run scripts/install-deps "
                        "(it runs npm ci), or configure with -DSCANFIT_VIEWER=OFF to build without `scanfit view`.")
  endif()
  add_custom_command(
    OUTPUT ${CMAKE_BINARY_DIR}/web/viewer.js
    COMMAND ${SCANFIT_ESBUILD} ${PROJECT_SOURCE_DIR}/web/src/main.js --bundle --minify --format=iife --target=es2020
            --log-level=warning --outfile=${CMAKE_BINARY_DIR}/web/viewer.js
    DEPENDS ${SCANFIT_WEB_SOURCES} ${PROJECT_SOURCE_DIR}/package-lock.json
    COMMENT "Bundling the viewer (web/src and three.js) with esbuild"
    VERBATIM)
  add_custom_command(
    OUTPUT ${CMAKE_BINARY_DIR}/web/viewer_page.cpp
    COMMAND ${CMAKE_COMMAND} -DTEMPLATE=${PROJECT_SOURCE_DIR}/web/viewer.html -DBUNDLE=${CMAKE_BINARY_DIR}/web/viewer.js
            -DOUTPUT=${CMAKE_BINARY_DIR}/web/viewer_page.cpp -P ${PROJECT_SOURCE_DIR}/cmake/embed_viewer.cmake
    DEPENDS ${PROJECT_SOURCE_DIR}/web/viewer.html ${CMAKE_BINARY_DIR}/web/viewer.js
            ${PROJECT_SOURCE_DIR}/cmake/embed_viewer.cmake
    COMMENT "Embedding the viewer page"
    VERBATIM)
else()
  add_custom_command(
    OUTPUT ${CMAKE_BINARY_DIR}/web/viewer_page.cpp
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_BINARY_DIR}/web/viewer_page.cpp -P
            ${PROJECT_SOURCE_DIR}/cmake/embed_viewer.cmake
    DEPENDS ${PROJECT_SOURCE_DIR}/cmake/embed_viewer.cmake
    COMMENT "A build without the viewer: an empty page template"
    VERBATIM)
endif()
