find_package(GTest REQUIRED)
find_program(XVFB_RUN xvfb-run REQUIRED)

# A GoogleTest binary linked with the core library, knowing where the sources, the
# raymarch binary and the test output folder are.
function(raymarch_test_binary name)
  add_executable(${name} ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/support/gl_test.cpp)
  target_compile_options(${name} PRIVATE ${RAYMARCH_WARNINGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE raymarch_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    RAYMARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RAYMARCH_BINARY="$<TARGET_FILE:raymarch>"
    RAYMARCH_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
  add_dependencies(${name} raymarch)
endfunction()

# Headless tests (EGL: a GPU if there is one, else llvmpipe), one ctest entry per test.
file(GLOB RAYMARCH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
raymarch_test_binary(raymarch_tests ${RAYMARCH_TEST_SOURCES})
include(GoogleTest)
gtest_discover_tests(raymarch_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Viewer tests need a display: one binary, run as one ctest entry under a virtual X server.
file(GLOB RAYMARCH_VIEWER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/*_test.cpp)
raymarch_test_binary(raymarch_viewer_tests ${RAYMARCH_VIEWER_TEST_SOURCES})
add_test(NAME Viewer.UnderXvfb
         COMMAND ${XVFB_RUN} -a -s "-screen 0 640x480x24" $<TARGET_FILE:raymarch_viewer_tests>)
set_tests_properties(Viewer.UnderXvfb PROPERTIES TIMEOUT 900)

# The command-line viewer opens a real window, renders a few frames and exits.
add_test(NAME Viewer.OpensRendersAndQuitsUnderXvfb
         COMMAND ${XVFB_RUN} -a -s "-screen 0 640x480x24"
                 $<TARGET_FILE:raymarch> view ${PROJECT_SOURCE_DIR}/scenes/thesis.json
                 --size 64x48 --frames 5 --gl-debug)
set_tests_properties(Viewer.OpensRendersAndQuitsUnderXvfb PROPERTIES
  TIMEOUT 300 FAIL_REGULAR_EXPRESSION "GL error|raymarch: error")

# docs/scene.schema.json against the loader: every example and a generated scene validate,
# each place's keys, required keys and bounds match the loader's, and bad snippets fail both
# (python3 with python3-jsonschema; see tests/schema/validate_scenes.py).
find_program(PYTHON3 python3 REQUIRED)
add_test(NAME Schema.ValidatesScenesAndRejectsBadOnes
         COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/schema/validate_scenes.py
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:raymarch>)
set_tests_properties(Schema.ValidatesScenesAndRejectsBadOnes PROPERTIES TIMEOUT 300)

# bench/plot.py draws the scaling plot: marker positions from the log mapping of synthetic bench
# files, order, legend and title; bad input fails with one line and no output file.
add_test(NAME Bench.PlotDrawsTheLogLogPlot
         COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/bench/plot_test.py)
set_tests_properties(Bench.PlotDrawsTheLogLogPlot PROPERTIES TIMEOUT 120)
