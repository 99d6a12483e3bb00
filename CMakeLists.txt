cmake_minimum_required(VERSION 3.25)
project(gltf-bake VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(draco REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED osmesa)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
find_library(STB_LIBRARY stb REQUIRED)

set(GB_WARNINGS -Wall -Wextra)

# tinygltf's implementation, compiled here with Draco on: Debian's libtinygltf is built without it,
# so every KHR_draco_mesh_compression file would fail. Its own target because it takes ~20 s.
add_library(gb_tinygltf STATIC src/io/tinygltf_impl.cpp)
target_include_directories(gb_tinygltf SYSTEM PUBLIC ${STB_INCLUDE_DIR})
target_compile_definitions(gb_tinygltf PUBLIC TINYGLTF_ENABLE_DRACO TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE
                                              TINYGLTF_NO_STB_IMAGE_WRITE)
target_link_libraries(gb_tinygltf PUBLIC draco::draco nlohmann_json::nlohmann_json ${STB_LIBRARY})

# One static library per room of src/, each globbing its own folder so a room grows without touching
# this file, and a half-written file in one room does not stop the others from building.
function(gb_room name)
  cmake_parse_arguments(R "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  list(REMOVE_ITEM srcs ${CMAKE_CURRENT_SOURCE_DIR}/src/io/tinygltf_impl.cpp)
  if(NOT srcs)
    add_library(gb_${name} INTERFACE)
    target_include_directories(gb_${name} INTERFACE src)
    target_link_libraries(gb_${name} INTERFACE ${R_DEPS})
    return()
  endif()
  add_library(gb_${name} STATIC ${srcs})
  target_include_directories(gb_${name} PUBLIC src)
  target_compile_options(gb_${name} PRIVATE ${GB_WARNINGS})
  target_compile_definitions(gb_${name} PUBLIC GLTF_BAKE_VERSION="${PROJECT_VERSION}")
  target_link_libraries(gb_${name} PUBLIC ${R_DEPS})
endfunction()

gb_room(math   DEPS glm::glm)
gb_room(interp DEPS gb_math)
gb_room(io     DEPS gb_tinygltf nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer)
gb_room(anim   DEPS gb_io gb_interp)
gb_room(bake   DEPS gb_anim)
# render opens libOSMesa at run time (render/context.cpp): only its headers are needed here.
pkg_get_variable(OSMESA_INCLUDEDIR osmesa includedir)
gb_room(render DEPS gb_anim ${CMAKE_DL_LIBS})
target_include_directories(gb_render SYSTEM PUBLIC ${OSMESA_INCLUDEDIR})

# The commands as an object library (their self-registration must not be dropped by the linker),
# so that the fuzz targets can run the same command line in-process.
file(GLOB GB_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
list(REMOVE_ITEM GB_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/main.cpp)
add_library(gb_cli OBJECT ${GB_CLI_SOURCES})
target_compile_options(gb_cli PRIVATE ${GB_WARNINGS})
target_link_libraries(gb_cli PUBLIC gb_bake gb_render CLI11::CLI11)
add_executable(gltf-bake src/cli/main.cpp)
target_compile_options(gltf-bake PRIVATE ${GB_WARNINGS})
target_link_libraries(gltf-bake PRIVATE gb_cli)

# The generator of the project's own test assets (data/ and the malformed cases).
file(GLOB GB_GEN_SOURCES CONFIGURE_DEPENDS data/gen/*.cpp)
if(GB_GEN_SOURCES)
  add_executable(gltf-bake-gen ${GB_GEN_SOURCES})
  target_compile_options(gltf-bake-gen PRIVATE ${GB_WARNINGS})
  target_link_libraries(gltf-bake-gen PRIVATE gb_io draco::draco nlohmann_json::nlohmann_json)
endif()

option(GB_BUILD_BENCH "Build the Google Benchmark targets" ON)
if(GB_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# libFuzzer targets (clang only, off by default so the normal build stays GCC): tests/fuzz/.
option(GB_FUZZ "Build the libFuzzer + ASan/UBSan fuzz targets (needs clang)" OFF)
if(GB_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)
  add_subdirectory(tests/fuzz)
endif()

# Install rules and packaging (cmake --install, cpack -G DEB).
include(cmake/install.cmake OPTIONAL)
