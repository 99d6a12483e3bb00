# libFuzzer targets (cmake -DGB_FUZZ=ON with clang; see tests/fuzz/README.md). Every target of the
# project is instrumented here, not only the fuzz targets: coverage guidance and the sanitizers
# must see into the loader, the commands and tinygltf, where the bugs are.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "GB_FUZZ needs clang (libFuzzer): configure with -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
endif()

# ASan + UBSan on everything; a UBSan report aborts, so libFuzzer sees it as a crash.
set(GB_FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

get_property(gb_targets DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTY BUILDSYSTEM_TARGETS)
foreach(t ${gb_targets})
  get_target_property(type ${t} TYPE)
  if(type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "OBJECT_LIBRARY" OR type STREQUAL "EXECUTABLE")
    target_compile_options(${t} PRIVATE ${GB_FUZZ_SANITIZE} -fsanitize=fuzzer-no-link)
    target_link_options(${t} INTERFACE ${GB_FUZZ_SANITIZE})
    if(type STREQUAL "EXECUTABLE")
      target_link_options(${t} PRIVATE ${GB_FUZZ_SANITIZE})
    endif()
  endif()
endforeach()

# One executable per target: fuzz_<name>.cpp plus the shared driver (temp files, quiet output,
# the command lines a regression replays, the CPU limit per input). The targets that run the
# command line (inspect, bake, sample) link every command and commands.cpp; the in-process ones
# only the rooms they reach, so they build early and stay small.
set(GB_FUZZ_LIBS_render gb_render)
set(GB_FUZZ_LIBS_load gb_anim)
set(GB_FUZZ_LIBS_interp gb_interp nlohmann_json::nlohmann_json)
file(GLOB GB_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(GB_FUZZ_TARGETS "")
foreach(src ${GB_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  string(REPLACE "fuzz_" "" short ${name})
  if(DEFINED GB_FUZZ_LIBS_${short})
    add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/driver.cpp)
    target_link_libraries(${name} PRIVATE ${GB_FUZZ_LIBS_${short}})
  else()
    add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/driver.cpp ${CMAKE_CURRENT_SOURCE_DIR}/commands.cpp)
    target_link_libraries(${name} PRIVATE gb_cli)
  endif()
  target_compile_options(${name} PRIVATE ${GB_WARNINGS} ${GB_FUZZ_SANITIZE} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE ${GB_FUZZ_SANITIZE} -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE GB_FUZZ_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  list(APPEND GB_FUZZ_TARGETS ${name})
endforeach()
add_custom_target(fuzz_all DEPENDS ${GB_FUZZ_TARGETS})
