find_package(GTest REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# Unit tests: one binary per room, from every tests/unit/<room>_*.cpp, so a room adds a file and
# nothing else, and one room's broken test does not stop another's.
include(GoogleTest)
foreach(room math interp io anim bake render)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${room}_*.cpp)
  if(NOT srcs)
    continue()
  endif()
  add_executable(test_${room} ${srcs})
  target_compile_options(test_${room} PRIVATE ${GB_WARNINGS})
  target_link_libraries(test_${room} PRIVATE gb_${room} GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${room} PRIVATE
    GB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GB_TESTDATA="${PROJECT_BINARY_DIR}/testdata")
  gtest_discover_tests(test_${room} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${room}."
    PROPERTIES FIXTURES_REQUIRED assets
               ENVIRONMENT "GB_SHARED_ASSETS=${PROJECT_SOURCE_DIR}/../shared/assets")
endforeach()

# Test assets: made fresh by the project's own generator into the build tree before any test.
if(TARGET gltf-bake-gen)
  add_test(NAME generate_assets
           COMMAND gltf-bake-gen --out ${PROJECT_BINARY_DIR}/testdata)
  set_tests_properties(generate_assets PROPERTIES FIXTURES_SETUP assets)
endif()

# CLI tests: each tests/cli/test_*.py is a Python unittest module run against the built binary.
file(GLOB GB_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.py)
foreach(t ${GB_CLI_TESTS})
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME cli_${name} COMMAND Python3::Interpreter ${t})
  set_tests_properties(cli_${name} PROPERTIES
    FIXTURES_REQUIRED assets
    ENVIRONMENT "GLTF_BAKE=$<TARGET_FILE:gltf-bake>;GB_GEN=$<TARGET_FILE:gltf-bake-gen>;GB_SOURCE_DIR=${PROJECT_SOURCE_DIR};GB_TESTDATA=${PROJECT_BINARY_DIR}/testdata;GB_SHARED_ASSETS=${PROJECT_SOURCE_DIR}/../shared/assets;GB_VALIDATOR=${PROJECT_SOURCE_DIR}/tools/validator/validate.mjs")
endforeach()
