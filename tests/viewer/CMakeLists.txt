# Viewer tests, run by node's test runner. graph_model: the graph2nav/1 reader without a browser.
# The `browser` ones drive Debian's Chromium (headless, SwiftShader WebGL) through playwright-core
# from viewer/node_modules and need the built viewer (viewer/dist, made by scripts/setup.sh);
# scripts/test.sh leaves them out of the sanitizer build. Screenshots go to build/viewer-artefacts.
find_program(G2N_NODE node)
if(NOT G2N_NODE)
  message(WARNING "node not found: the viewer tests are not registered")
  return()
endif()

set(g2n_viewer_env
  "G2N_CLI=$<TARGET_FILE:graph2nav_cli>"
  "G2N_ARTEFACT_DIR=${CMAKE_BINARY_DIR}/viewer-artefacts"
  "G2N_VIEWER_DIR=${PROJECT_SOURCE_DIR}/viewer/dist")

# scene_buffers: the merged geometry and edge-sample order of viewer/src/scene.js (three.js from
# viewer/node_modules, no browser).
foreach(suite graph_model scene_buffers)
  add_test(NAME viewer.${suite}
           COMMAND ${G2N_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/${suite}.test.mjs)
  set_tests_properties(viewer.${suite} PROPERTIES LABELS viewer TIMEOUT 60)
endforeach()

foreach(suite viewer_page viewer_cli)
  add_test(NAME viewer.${suite}
           COMMAND ${G2N_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/${suite}.test.mjs)
  # One Chromium at a time: two cores, and SwiftShader renders on the CPU.
  set_tests_properties(viewer.${suite} PROPERTIES LABELS "browser;viewer" TIMEOUT 300
                       RESOURCE_LOCK g2n_chromium ENVIRONMENT "${g2n_viewer_env}")
endforeach()
