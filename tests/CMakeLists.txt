find_package(GTest REQUIRED)
file(GLOB RAYMARCH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_executable(raymarch_tests ${RAYMARCH_TEST_SOURCES})
target_compile_options(raymarch_tests PRIVATE ${RAYMARCH_WARNINGS})
target_include_directories(raymarch_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(raymarch_tests PRIVATE raymarch_core GTest::gtest GTest::gtest_main)
target_compile_definitions(raymarch_tests PRIVATE
  RAYMARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RAYMARCH_BINARY="$<TARGET_FILE:raymarch>"
  RAYMARCH_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
add_dependencies(raymarch_tests raymarch)
include(GoogleTest)
gtest_discover_tests(raymarch_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The viewer opens a real window under a virtual X server, renders a few frames and exits.
find_program(XVFB_RUN xvfb-run REQUIRED)
add_test(NAME Viewer.OpensRendersAndQuitsUnderXvfb
         COMMAND ${XVFB_RUN} -a -s "-screen 0 640x480x24"
                 $<TARGET_FILE:raymarch> view ${PROJECT_SOURCE_DIR}/scenes/thesis.json
                 --size 64x48 --frames 5 --gl-debug)
set_tests_properties(Viewer.OpensRendersAndQuitsUnderXvfb PROPERTIES
  TIMEOUT 300 FAIL_REGULAR_EXPRESSION "GL error|raymarch: error")
