# Tests in node and headless Chromium against real external tools (README.md here): the Khronos
# glTF Validator and three.js's GLTFLoader on the GLB answer. Their npm packages are installed by
# the fixture test browser.npm (tools/browser-deps.sh) into the build folder, at the versions of
# package-lock.json. node, npm and chromium are Debian packages (tools/install-deps.sh); without
# them these tests fail rather than skip.
find_program(LIGHTCAST_NODE NAMES node nodejs)
find_program(LIGHTCAST_CHROMIUM NAMES chromium chromium-browser PATHS /usr/bin)
if(NOT LIGHTCAST_NODE)
  set(LIGHTCAST_NODE node)
endif()
if(NOT LIGHTCAST_CHROMIUM)
  set(LIGHTCAST_CHROMIUM /usr/bin/chromium)
endif()
set(LIGHTCAST_NPM_DIR ${CMAKE_BINARY_DIR}/npm)
set(LIGHTCAST_BROWSER_WORK ${CMAKE_CURRENT_BINARY_DIR}/work)

add_test(NAME browser.npm
         COMMAND bash ${PROJECT_SOURCE_DIR}/tools/browser-deps.sh ${LIGHTCAST_NPM_DIR})
set_tests_properties(browser.npm PROPERTIES FIXTURES_SETUP browser_npm LABELS browser TIMEOUT 600)

# The scenes: a mesh and a box under transforms, every primitive, two-sided lighting with
# culling and clockwise fronts, a file of two pieces with a skewed (baked) transform, and the
# glmark2 bunny from examples/ (Phong: no render comparison).
set(LIGHTCAST_GLB_SCENES
  ${CMAKE_CURRENT_SOURCE_DIR}/scenes/transformed-mesh.json
  ${CMAKE_CURRENT_SOURCE_DIR}/scenes/primitives.json
  ${CMAKE_CURRENT_SOURCE_DIR}/scenes/two-sided.json
  ${CMAKE_CURRENT_SOURCE_DIR}/scenes/pieces.json
  ${PROJECT_SOURCE_DIR}/examples/bunny.json)
set(LIGHTCAST_BROWSER_ARGS --npm ${LIGHTCAST_NPM_DIR} --lightcast $<TARGET_FILE:lightcast>)

add_test(NAME browser.gltf_validator
         COMMAND ${LIGHTCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/glb_validator_test.mjs
                 ${LIGHTCAST_BROWSER_ARGS} --work ${LIGHTCAST_BROWSER_WORK}/validator
                 ${LIGHTCAST_GLB_SCENES})
add_test(NAME browser.three_glb
         COMMAND ${LIGHTCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/three_glb_test.mjs
                 ${LIGHTCAST_BROWSER_ARGS} --work ${LIGHTCAST_BROWSER_WORK}/three
                 --chromium ${LIGHTCAST_CHROMIUM} ${LIGHTCAST_GLB_SCENES})
set_tests_properties(browser.gltf_validator browser.three_glb PROPERTIES
                     FIXTURES_REQUIRED browser_npm LABELS browser TIMEOUT 300)

# The playground page (issue 15) on a real lightcast-server: the bunny from the file input, a
# light moved, the spot-cutoff error at its pointer, "copy as curl" run by bash, downloads,
# keyboard, a phone's viewport, no console errors. Screenshots in work/playground/.
add_test(NAME browser.playground
         COMMAND ${LIGHTCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/playground_test.mjs
                 --npm ${LIGHTCAST_NPM_DIR} --server $<TARGET_FILE:lightcast-server>
                 --work ${LIGHTCAST_BROWSER_WORK}/playground --chromium ${LIGHTCAST_CHROMIUM})
set_tests_properties(browser.playground PROPERTIES
                     FIXTURES_REQUIRED browser_npm LABELS browser TIMEOUT 300)

# The page's JSON Pointer -> text span (which marks a server error in the scene text) against
# JSON.parse, on random documents and every pointer into them; node only.
add_test(NAME browser.json_pointer
         COMMAND ${LIGHTCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/json_pointer_test.mjs)
set_tests_properties(browser.json_pointer PROPERTIES LABELS browser TIMEOUT 120)
