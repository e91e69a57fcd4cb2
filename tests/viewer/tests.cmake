# The viewer in a real browser (viewer_test.mjs: Debian's chromium, headless, software WebGL, driven
# by playwright-core). It skips (exit 77) where chromium or node_modules is missing, and in the
# sanitizer build, where it would test the browser rather than our code.
set(viewer_test_skip "")
find_program(SCANFIT_NODE node)
if(SCANFIT_SANITIZE)
  set(viewer_test_skip "the browser test does not run in the sanitizer build")
elseif(NOT SCANFIT_VIEWER)
  set(viewer_test_skip "built without the viewer (SCANFIT_VIEWER=OFF)")
elseif(NOT SCANFIT_NODE)
  set(viewer_test_skip "no node (scripts/install-deps installs Node.js)")
endif()
if(viewer_test_skip)
  add_test(NAME Viewer.InTheBrowser COMMAND sh -c "echo 'SKIP: ${viewer_test_skip}'; exit 77")
else()
  add_test(NAME Viewer.InTheBrowser
           COMMAND ${SCANFIT_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer_test.mjs $<TARGET_FILE:scanfit_cli>
                   ${CMAKE_CURRENT_BINARY_DIR}/viewer-test)
endif()
set_tests_properties(Viewer.InTheBrowser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
