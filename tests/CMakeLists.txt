find_package(GTest REQUIRED)
include(GoogleTest)

# Native suites: one test file per header, mirrored under tests/native/.
file(GLOB_RECURSE MARIONETTE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/native/*.cpp)
add_executable(marionette_tests ${MARIONETTE_TEST_SOURCES})
target_link_libraries(marionette_tests PRIVATE marionette GTest::gtest GTest::gtest_main)
gtest_discover_tests(marionette_tests TEST_PREFIX "native." DISCOVERY_TIMEOUT 60)

# Blender suites: pytest inside `blender -b`, one CTest entry per folder under tests/blender/.
file(GLOB MARIONETTE_BLENDER_SUITES LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/blender/*)
foreach(suite_dir ${MARIONETTE_BLENDER_SUITES})
  if(IS_DIRECTORY ${suite_dir} AND NOT suite_dir MATCHES "__pycache__")
    get_filename_component(suite ${suite_dir} NAME)
    add_test(NAME blender.${suite}
      COMMAND ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
              --python ${CMAKE_CURRENT_SOURCE_DIR}/blender/run_pytest.py -- ${suite_dir})
    set_tests_properties(blender.${suite} PROPERTIES
      ENVIRONMENT "BLENDER_USER_SCRIPTS=${CMAKE_BINARY_DIR}/stage;MARIONETTE_SOURCE=${PROJECT_SOURCE_DIR};MARIONETTE_BUILD=${CMAKE_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1"
      TIMEOUT 900)
  endif()
endforeach()

# The stress harness (tests/stress/): 100 seeded sequences of 30 user actions on the stack, each
# in a child Blender, every invariant checked after every step; a failure is shrunk and printed
# as its replay command. And 10,000 evaluations of a stack of every kind in constant memory.
add_test(NAME stress.quick
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/stress/run_stress.py --sequences 100 --steps 30
          --shrink-seconds 300 --blender ${BLENDER_EXECUTABLE})
add_test(NAME stress.memory
  COMMAND ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
          --python ${CMAKE_CURRENT_SOURCE_DIR}/stress/memory.py)
set_tests_properties(stress.quick stress.memory PROPERTIES
  ENVIRONMENT "BLENDER_USER_SCRIPTS=${CMAKE_BINARY_DIR}/stage;MARIONETTE_SOURCE=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 900)

# The UI test: every panel drawn in a real Blender window under Xvfb (tests/ui/, started by
# scripts/screenshots.py, which fails on any error a draw prints to the console).
add_test(NAME ui.panels
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/screenshots.py
          --output ${CMAKE_BINARY_DIR}/ui --blender ${BLENDER_EXECUTABLE})
set_tests_properties(ui.panels PROPERTIES
  ENVIRONMENT "BLENDER_USER_SCRIPTS=${CMAKE_BINARY_DIR}/stage;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 300)
