cmake_minimum_required(VERSION 3.25)
project(demea VERSION 0.1.0 LANGUAGES C CXX)
set(DEMEA_RELEASE_DATE 2026-12-16)  # of this version, for the AppStream release entry

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(DEMEA_WERROR "Treat warnings in DEMEA's own code as errors" OFF)
option(DEMEA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DEMEA_SANITIZE_THREAD "Build Studio and its tests with ThreadSanitizer (preset tsan)" OFF)
option(DEMEA_BUILD_TESTS "Build the GoogleTest suites and benchmarks" ON)
option(DEMEA_BUILD_GUI "Build DEMEA Studio (Qt 6 + VTK)" ON)
# libFuzzer targets of every file reader (tests/fuzz); clang only, preset "fuzz". The whole engine
# is built with AddressSanitizer and UBSan at -O0 (fast to build); tests/fuzz gives the readers
# themselves -O1 and libFuzzer's coverage instrumentation.
option(DEMEA_FUZZ "Build the libFuzzer targets in tests/fuzz (clang)" OFF)
# The Python module `demea` (python/, pybind11): on by default where pybind11 (Debian's
# pybind11-dev) is found; it needs the networks (LibTorch), as the CLI does.
find_path(DEMEA_PYBIND11_INCLUDE_DIR pybind11/pybind11.h)
if(DEMEA_PYBIND11_INCLUDE_DIR)
  set(demea_python_default ON)
else()
  set(demea_python_default OFF)
endif()
option(DEMEA_PYTHON "Build the Python module demea and the Blender add-on (python/, blender/)" ${demea_python_default})
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)  # the demea-studio package (DemeaPackaging)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(DemeaWarnings)
include(DemeaPlugin)

if(DEMEA_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DEMEA_FUZZ needs clang (cmake --preset fuzz)")
endif()
if((DEMEA_SANITIZE OR DEMEA_FUZZ) AND DEMEA_SANITIZE_THREAD)
  message(FATAL_ERROR "ThreadSanitizer excludes AddressSanitizer (presets tsan and asan, fuzz)")
endif()
# Undefined behaviour aborts, so a test that meets it fails. The asan preset's flags are the fuzz
# preset's, so the engine objects of one are ccache hits for the other.
if(DEMEA_SANITIZE OR DEMEA_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# ThreadSanitizer instruments Studio's code (gui/, tests/gui: its worker threads and everything
# they share); the engine keeps the release preset's flags, so ccache shares its objects with
# build/release, and every program links the TSan runtime.
if(DEMEA_SANITIZE_THREAD)
  set(DEMEA_TSAN_OPTIONS -fsanitize=thread -g -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(assimp REQUIRED)

set(DEMEA_RESOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/resources")  # tests and tools only
# Installed and built programs find their files relative to themselves (demea/core/install_paths.hpp):
# <prefix>/share/demea and <prefix>/lib/demea/plugins. The build folder mirrors that layout, so the
# programs run from the build tree with no source path compiled into them.
set(DEMEA_INSTALL_RESOURCE_DIR share/demea)
set(DEMEA_INSTALL_PLUGIN_DIR lib/demea/plugins)
set(DEMEA_BUILD_PLUGIN_DIR ${CMAKE_BINARY_DIR}/${DEMEA_INSTALL_PLUGIN_DIR})
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share ${DEMEA_BUILD_PLUGIN_DIR})
file(CREATE_LINK ${DEMEA_RESOURCE_DIR} ${CMAKE_BINARY_DIR}/${DEMEA_INSTALL_RESOURCE_DIR} SYMBOLIC)

add_subdirectory(engine)
add_subdirectory(plugins)

# demea_formats: the geometry core with every built-in plugin (formats and data sources), for what
# reads and writes files but needs no networks. demea_engine: the whole engine library, as the
# CLI, Studio and the engine tests link it.
add_library(demea_formats INTERFACE)
get_property(DEMEA_PLUGIN_TARGETS GLOBAL PROPERTY DEMEA_PLUGIN_TARGETS)
foreach(plugin ${DEMEA_PLUGIN_TARGETS})
  target_sources(demea_formats INTERFACE $<TARGET_OBJECTS:${plugin}>)
  target_link_libraries(demea_formats INTERFACE ${plugin})
endforeach()
target_link_libraries(demea_formats INTERFACE demea_core)
add_library(demea_engine INTERFACE)
if(TARGET demea_nn)
  target_link_libraries(demea_engine INTERFACE demea_nn)
endif()
target_link_libraries(demea_engine INTERFACE demea_formats)
add_subdirectory(engine/cli)
# Not in sanitizer builds: Debian's python3 cannot load a module that needs a sanitizer runtime.
if(DEMEA_PYTHON AND TARGET demea_nn AND NOT (DEMEA_FUZZ OR DEMEA_SANITIZE OR DEMEA_SANITIZE_THREAD))
  add_subdirectory(python)
  add_subdirectory(blender)
endif()
if(DEMEA_BUILD_GUI)
  add_subdirectory(gui)
endif()
if(DEMEA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEMEA_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
include(DemeaPackaging)
