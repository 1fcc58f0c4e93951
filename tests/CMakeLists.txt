find_package(GTest REQUIRED)
include(GoogleTest)

# demea_add_test(name SOURCES ... LIBS ... [XVFB]): one GoogleTest executable, tests discovered
# by ctest. DEMEA_TEST_DATA_DIR points at tests/data; DEMEA_RESOURCE_DIR at resources/.
function(demea_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    DEMEA_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    DEMEA_RESOURCE_DIR="${DEMEA_RESOURCE_DIR}"
    DEMEA_CLI_PATH="$<TARGET_FILE:demea>")
  demea_strict_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# Geometry and data suites link the core and its format plugins only, so they never wait on LibTorch.
file(GLOB core_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/core_*_test.cpp)
foreach(src ${core_tests})
  get_filename_component(stem ${src} NAME_WE)
  demea_add_test(${stem} SOURCES ${src} support/test_meshes.cpp LIBS demea_formats)
endforeach()

# Suites that need the whole engine (networks, bundles, plugins, CLI).
file(GLOB engine_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/engine_*_test.cpp)
foreach(src ${engine_tests})
  get_filename_component(stem ${src} NAME_WE)
  demea_add_test(${stem} SOURCES ${src} support/test_meshes.cpp LIBS demea_engine)
  add_dependencies(${stem} demea)  # CLI contract tests run the real binary
  # The network suites test demea_nn's private layers directly, so they see torch and engine/src.
  if(stem MATCHES "^engine_nn_" AND TARGET demea_nn)
    find_package(Torch REQUIRED)
    target_include_directories(${stem} PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
    target_link_libraries(${stem} PRIVATE ${TORCH_LIBRARIES})
  endif()
endforeach()

add_subdirectory(bench)
add_subdirectory(tools)

# Plugin modules built by the suite itself (tests/plugins); engine_plugins_test loads them.
add_subdirectory(plugins)
target_compile_definitions(engine_plugins_test PRIVATE DEMEA_TEST_PLUGIN_DIR="${DEMEA_TEST_PLUGIN_DIR}")
add_dependencies(engine_plugins_test demea_plugin_test_vtk demea_plugin_test_wrong_interface)
if(DEMEA_BUILD_GUI AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gui/CMakeLists.txt)
  add_subdirectory(gui)
endif()

# The skinned-asset suite writes second files of a rig with Assimp's own exporter.
target_link_libraries(core_skinned_asset_test PRIVATE assimp::assimp)

# The DFaust importer test writes its input with the HDF5 C API.
find_package(HDF5 REQUIRED COMPONENTS C)
target_link_libraries(core_dataset_import_test PRIVATE hdf5::hdf5)

# Every mesh of Debian's assimp-testmodels with >= 300 vertices in triangles gets a template, or a
# one-line reason naming the file; at least 95% must succeed (docs/template-corpus.md is its table).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME template_corpus_assimp_testmodels
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/template_corpus.py $<TARGET_FILE:demea> --jobs 1)
set_tests_properties(template_corpus_assimp_testmodels PROPERTIES TIMEOUT 1800)

# Resident memory of `demea train` per epoch (issue 17): 30 epochs on 60 hand samples must stay
# within 256 KiB per epoch after 10 warm-up epochs (about 7 s); tools/train_memory.py runs longer by
# hand. Short windows read one-time steps of the allocator (seen on some runs, not others, of the
# same binary) as growth: a 2.5 MiB step at epoch 4 of 6 (2 warm-up) read as 814 KiB per epoch, a
# 1.7 MiB step at epoch 9 of 10 (5 warm-up) as 543 KiB. Over 20 measured epochs such a step reads
# as at most about 130 KiB, while a steady leak of 256 KiB per epoch still reads as 256.
add_test(NAME cli_train_memory_per_epoch
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/train_memory.py $<TARGET_FILE:demea>
                 --epochs 30 --warmup 10 --count 120 --max-samples 60 --limit 256)
set_tests_properties(cli_train_memory_per_epoch PROPERTIES TIMEOUT 300)

# Exported glTF files must pass the Khronos validator (npm gltf-validator, installed by
# packaging/install-deps.sh into .cache/npm-tools).
find_program(DEMEA_NODE node REQUIRED)
set(DEMEA_GLTF_VALIDATOR_DIR ${PROJECT_SOURCE_DIR}/.cache/npm-tools/node_modules/gltf-validator
    CACHE PATH "Folder of the npm package gltf-validator")
add_test(NAME cli_gltf_export_passes_validator
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/gltf_export_check.sh $<TARGET_FILE:demea>
                 ${DEMEA_RESOURCE_DIR}/models/hand-demea-8.demea ${DEMEA_NODE} ${DEMEA_GLTF_VALIDATOR_DIR})
set_tests_properties(cli_gltf_export_passes_validator PROPERTIES TIMEOUT 300)

# The Python module (python/, tests/python): python3 -m pytest against the CLI on the same bundle.
if(TARGET demea_python)
  set(DEMEA_PYTHON_TEST_ENV PYTHONPATH=${CMAKE_BINARY_DIR}/python DEMEA_CLI=$<TARGET_FILE:demea>
      DEMEA_RESOURCE_DIR=${DEMEA_RESOURCE_DIR} DEMEA_TEST_BUNDLE=${DEMEA_RESOURCE_DIR}/models/hand-demea-8.demea
      PYTHONDONTWRITEBYTECODE=1)  # no __pycache__ in the source tree
  add_test(NAME python_module
           COMMAND ${DEMEA_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES ENVIRONMENT "${DEMEA_PYTHON_TEST_ENV}" TIMEOUT 600)
endif()

# Blender 3.4 (Debian package blender) opens what demea exports: the animated .glb with its shape
# keys and action, PC2 and MDD caches in the Mesh Cache modifier against the decoder's own frame,
# FBX and Collada vertex counts (tests/blender). About 1-2 minutes on 2 cores.
find_program(DEMEA_BLENDER blender)
if(DEMEA_BLENDER)
  add_test(NAME blender_opens_exports
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/blender/run_blender_checks.sh $<TARGET_FILE:demea>
                   ${DEMEA_RESOURCE_DIR}/models/hand-demea-8.demea ${DEMEA_BLENDER})
  set_tests_properties(blender_opens_exports PROPERTIES TIMEOUT 600)
  # The add-on (blender/demea_addon) with the built module on PYTHONPATH (tests/blender/check_addon.py).
  if(TARGET demea_python)
    set(work ${CMAKE_CURRENT_BINARY_DIR}/blender_addon)
    file(MAKE_DIRECTORY ${work})
    add_test(NAME blender_addon
             COMMAND ${DEMEA_BLENDER} -b --factory-startup --python-use-system-env
                     --python ${CMAKE_CURRENT_SOURCE_DIR}/blender/check_addon.py --
                     ${PROJECT_SOURCE_DIR}/blender ${DEMEA_RESOURCE_DIR}/models/hand-demea-8.demea $<TARGET_FILE:demea> ${work})
    set_tests_properties(blender_addon PROPERTIES ENVIRONMENT "${DEMEA_PYTHON_TEST_ENV}"
                         TIMEOUT 600)
    add_test(NAME blender_addon_missing_module
             COMMAND ${DEMEA_BLENDER} -b --factory-startup --python ${CMAKE_CURRENT_SOURCE_DIR}/blender/check_addon_missing_module.py
                     -- ${PROJECT_SOURCE_DIR}/blender ${DEMEA_RESOURCE_DIR}/models/hand-demea-8.demea)
    set_tests_properties(blender_addon_missing_module PROPERTIES TIMEOUT 120)
    # Undo of a handle edit needs Blender's window: Xvfb and Mesa's software OpenGL.
    find_program(DEMEA_XVFB_RUN xvfb-run)
    if(DEMEA_XVFB_RUN)
      add_test(NAME blender_addon_undo
               COMMAND ${DEMEA_XVFB_RUN} -a -s "-screen 0 1280x800x24" ${DEMEA_BLENDER} --factory-startup
                       --python-use-system-env --python ${CMAKE_CURRENT_SOURCE_DIR}/blender/check_addon_undo.py --
                       ${PROJECT_SOURCE_DIR}/blender ${DEMEA_RESOURCE_DIR}/models/hand-demea-8.demea)
      set_tests_properties(blender_addon_undo PROPERTIES ENVIRONMENT "${DEMEA_PYTHON_TEST_ENV};LIBGL_ALWAYS_SOFTWARE=1"
                           TIMEOUT 300)
    endif()
  endif()
else()
  message(STATUS "blender not found: the tests blender_opens_exports and blender_addon are not registered (packaging/install-deps.sh installs it)")
endif()

# The install test (tests/install/install_test.sh): cpack builds the .deb packages, dpkg -x unpacks
# them, and the installed programs run with the source and build folders hidden. Label "install";
# it needs root or unprivileged user namespaces (unshare) to hide the folders.
add_test(NAME install_package
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(install_package PROPERTIES LABELS install TIMEOUT 900)
