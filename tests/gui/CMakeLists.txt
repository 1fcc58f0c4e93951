# Studio GUI tests: real widgets driven with QTest under a virtual X server (VTK needs GLX; Qt's
# offscreen platform cannot host the views' native OpenGL windows). Rendered images are compared
# with baselines in baselines/; DEMEA_UPDATE_BASELINES=1 rewrites them.
find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
find_program(XVFB_RUN xvfb-run REQUIRED)
add_compile_options(${DEMEA_TSAN_OPTIONS})  # preset tsan
add_link_options(${DEMEA_STUDIO_LINK_OPTIONS})  # see gui/CMakeLists.txt
add_compile_options(${DEMEA_STUDIO_COMPILE_OPTIONS})

# Sanitized builds (ASan at -O0, TSan) run the real trainings many times slower, so their time
# limits, ctest's and the tests' own waits (DEMEA_TEST_TIME_SCALE), are scaled. The limits only
# guard against hangs; no GUI test measures speed with them.
if(DEMEA_SANITIZE OR DEMEA_SANITIZE_THREAD)
  set(time_scale 8)
else()
  set(time_scale 1)
endif()
math(EXPR gui_timeout "300 * ${time_scale}")

# demea_add_gui_test(name SOURCES ... [FIXTURE f] [ENVIRONMENT VAR=value ...]): one QtTest program
# over demea_studio_app, run under xvfb-run with software OpenGL.
function(demea_add_gui_test name)
  cmake_parse_arguments(T "" "FIXTURE" "SOURCES;ENVIRONMENT" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  set_target_properties(${name} PROPERTIES AUTOMOC ON)
  target_link_libraries(${name} PRIVATE demea_studio_app Qt6::Test)
  demea_strict_warnings(${name})
  vtk_module_autoinit(TARGETS ${name} MODULES ${VTK_LIBRARIES})
  add_test(NAME ${name} COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:${name}>)
  set(environment QT_QPA_PLATFORM=xcb LIBGL_ALWAYS_SOFTWARE=1 ${T_ENVIRONMENT})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${gui_timeout} ENVIRONMENT "${environment}")
  if(T_FIXTURE)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED ${T_FIXTURE})
  endif()
endfunction()
add_executable(gui_studio_test studio_test.cpp image_compare.cpp ${CMAKE_SOURCE_DIR}/tests/support/test_meshes.cpp)
set_target_properties(gui_studio_test PROPERTIES AUTOMOC ON)
target_include_directories(gui_studio_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(gui_studio_test PRIVATE demea_studio_app Qt6::Test)
target_compile_definitions(gui_studio_test PRIVATE
  DEMEA_GUI_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/baselines")
demea_strict_warnings(gui_studio_test)
vtk_module_autoinit(TARGETS gui_studio_test MODULES ${VTK_LIBRARIES})
add_test(NAME gui_studio_test
         COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:gui_studio_test>)
set_tests_properties(gui_studio_test PROPERTIES TIMEOUT ${gui_timeout} ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")

add_test(NAME gui_studio_selftest
         COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:demea-studio>
                 --selftest ${CMAKE_CURRENT_BINARY_DIR}/selftest)
set_tests_properties(gui_studio_selftest PROPERTIES TIMEOUT ${gui_timeout} ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")
# The soak (issue 17) scaled down: after the warm-up 300 slider moves, 30 handle drags and 10 bundle
# open/close cycles (about 1.5 min), each sample once Studio's idle memory release has run; a leak of
# 128 KiB or more per operation (a decoded mesh with its VTK arrays, a model) lifts the floor of the
# resident set past the limit. A leaked body mesh with its VTK arrays (about 200 KiB) still fails it,
# while a one-time step of a few MiB over 30 drags (Mesa's software rasterizer growing its scenes)
# does not. The full --soak 10000 is run by hand (docs/reliability.md).
# LP_NUM_THREADS=0: Mesa's llvmpipe rasterizes in the drawing thread. With its rasterizer threads,
# the frames still in flight at a sample hold about 20 MiB of window textures, or not, depending on
# the machine's load (measured: heap in use 145 or 165 MiB at the same drag, so one step of a loaded
# run failed the drags' floor); without them every sample reads 144.8 MiB, and what is left to
# rise is Studio's own memory. A phase fails when its floor rises too fast over the whole phase and
# over each half of it, so memory taken once (a step) passes and a leak does not.
add_test(NAME gui_studio_soak
         COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:demea-studio> --soak 300 --soak-limit 131072)
set_tests_properties(gui_studio_soak PROPERTIES TIMEOUT 600 ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1;LP_NUM_THREADS=0")

# Its memory limit is twice the soak's: random actions open bundles and fill caches, and this run's
# floor read 94k-148k KiB per 1000 actions over the whole run against the soak's 131k; the soak
# above is the strict leak test, this one catches what grows much faster.
# The monkey (issue 31): 300 random user actions with seed 1 on the demo model, their dialogs
# answered at random, every check after every action (docs/reliability.md, Monkey). The sandbox's
# full and read-only folders are tmpfs mounts in a private mount namespace where one is allowed.
if(STUDIO_WITH_MODEL)
  set(monkey_dir ${CMAKE_CURRENT_BINARY_DIR}/monkey)
  add_test(NAME gui_studio_monkey
           COMMAND sh -c "rm -rf '${monkey_dir}' && exec '${XVFB_RUN}' -a -s '-screen 0 1920x1080x24' '$<TARGET_FILE:demea-studio>' --monkey 300 --seed 1 --monkey-dir '${monkey_dir}' --soak-limit 262144")
  set_tests_properties(gui_studio_monkey PROPERTIES TIMEOUT ${gui_timeout} ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")
  # Crash recovery: the monkey killed with SIGKILL 10 times at random moments; each next start
  # must restore what the killed one held within its last 10 seconds.
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME gui_studio_monkey_kills
             COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" ${Python3_EXECUTABLE}
                     ${CMAKE_CURRENT_SOURCE_DIR}/monkey_kill_test.py --studio $<TARGET_FILE:demea-studio>
                     --dir ${CMAKE_CURRENT_BINARY_DIR}/monkey-kills --kills 10)
    set_tests_properties(gui_studio_monkey_kills PROPERTIES TIMEOUT 900 ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")
  endif()
endif()

# The model panels need a real bundle: a fixture generates a small hand dataset and trains one
# epoch on 40 samples (about 15 s), and the panel test uses it.
if(TARGET demea AND STUDIO_WITH_MODEL)
  set(tiny_dir ${CMAKE_CURRENT_BINARY_DIR}/tiny)
  add_test(NAME gui_tiny_bundle
           COMMAND sh -c "rm -rf '${tiny_dir}' && '$<TARGET_FILE:demea>' data hand --count 120 --seed 3 --out '${tiny_dir}/hand' && '$<TARGET_FILE:demea>' train --data '${tiny_dir}/hand' --template '${tiny_dir}/hand/template.ply' --model demea --latent 8 --epochs 1 --threads 1 --max-samples 40 --seed 1 --out '${tiny_dir}/hand-demea-8.demea'")
  set_tests_properties(gui_tiny_bundle PROPERTIES FIXTURES_SETUP tiny_bundle TIMEOUT ${gui_timeout})
  set(tiny_environment DEMEA_TEST_BUNDLE=${tiny_dir}/hand-demea-8.demea DEMEA_TEST_DATA=${tiny_dir}/hand)
  demea_add_gui_test(gui_panels_test SOURCES panels_test.cpp FIXTURE tiny_bundle ENVIRONMENT ${tiny_environment})
  # The Latent map dock (issue 16) on the same bundle, and its hover frame time over 50,000 points.
  demea_add_gui_test(gui_latent_map_test SOURCES latent_map_test.cpp FIXTURE tiny_bundle ENVIRONMENT ${tiny_environment})
  # The image-to-mesh view (issue 14): depth images of 6 + 6 samples of the tiny hand set and a
  # ResNet-18 of width 16 depth-to-mesh model at 32 pixels, 3 epochs at learning rate 1e-3 behind the tiny bundle (seconds).
  add_test(NAME gui_tiny_image_bundle
           COMMAND sh -c "rm -rf '${tiny_dir}/hand-depth' '${tiny_dir}/hand-d2m.demea' && '$<TARGET_FILE:demea>' data render '${tiny_dir}/hand' --modality depth --size 32 --max-samples 6 --seed 2 --out '${tiny_dir}/hand-depth' && '$<TARGET_FILE:demea>' train-image --bundle '${tiny_dir}/hand-demea-8.demea' --images '${tiny_dir}/hand-depth' --modality depth --backbone resnet18 --width 16 --size 32 --epochs 3 --learning-rate 1e-3 --threads 1 --out '${tiny_dir}/hand-d2m.demea'")
  set_tests_properties(gui_tiny_image_bundle PROPERTIES FIXTURES_SETUP tiny_image_bundle FIXTURES_REQUIRED tiny_bundle TIMEOUT ${gui_timeout})
  demea_add_gui_test(gui_image_view_test SOURCES image_view_test.cpp FIXTURE tiny_image_bundle
                     ENVIRONMENT ${tiny_environment} DEMEA_TEST_IMAGE_BUNDLE=${tiny_dir}/hand-d2m.demea
                     DEMEA_TEST_IMAGES=${tiny_dir}/hand-depth)
endif()

# Editing the shipped demo hand (issue 11): selection, pins, drags, undo, sessions, crash recovery.
if(STUDIO_WITH_MODEL)
  add_executable(gui_editing_test editing_test.cpp)
  set_target_properties(gui_editing_test PROPERTIES AUTOMOC ON)
  target_link_libraries(gui_editing_test PRIVATE demea_studio_app Qt6::Test)
  demea_strict_warnings(gui_editing_test)
  vtk_module_autoinit(TARGETS gui_editing_test MODULES ${VTK_LIBRARIES})
  add_test(NAME gui_editing_test
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:gui_editing_test>)
  set_tests_properties(gui_editing_test PROPERTIES TIMEOUT ${gui_timeout}
    ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")
endif()

# File > New model from character on real assimp-testmodels assets (poses 60, one epoch: about
# 10 s on two cores); needs no fixture.
if(STUDIO_WITH_MODEL)
  add_executable(gui_character_test character_test.cpp)
  set_target_properties(gui_character_test PROPERTIES AUTOMOC ON)
  target_link_libraries(gui_character_test PRIVATE demea_studio_app Qt6::Test)
  demea_strict_warnings(gui_character_test)
  vtk_module_autoinit(TARGETS gui_character_test MODULES ${VTK_LIBRARIES})
  add_test(NAME gui_character_test
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:gui_character_test>)
  set_tests_properties(gui_character_test PROPERTIES TIMEOUT ${gui_timeout}
    ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1;DEMEA_TEST_TIME_SCALE=${time_scale}")
endif()

# A model whose test set is missing (issue 13): the fixture trains a small bundle, then moves its
# dataset away; the test regenerates it from the bundle's provenance.
if(TARGET demea AND STUDIO_WITH_MODEL)
  set(regen_dir ${CMAKE_CURRENT_BINARY_DIR}/regeneration)
  add_test(NAME gui_regeneration_bundle
           COMMAND sh -c "rm -rf '${regen_dir}' && '$<TARGET_FILE:demea>' data hand --count 60 --seed 5 --identities 2 --out '${regen_dir}/hand' && '$<TARGET_FILE:demea>' train --data '${regen_dir}/hand' --template '${regen_dir}/hand/template.ply' --model demea --latent 8 --epochs 1 --threads 1 --max-samples 20 --seed 1 --out '${regen_dir}/hand-demea-8.demea' && mv '${regen_dir}/hand' '${regen_dir}/original'")
  set_tests_properties(gui_regeneration_bundle PROPERTIES FIXTURES_SETUP regeneration_bundle TIMEOUT ${gui_timeout})
  add_executable(gui_dataset_regeneration_test dataset_regeneration_test.cpp)
  set_target_properties(gui_dataset_regeneration_test PROPERTIES AUTOMOC ON)
  target_link_libraries(gui_dataset_regeneration_test PRIVATE demea_studio_app Qt6::Test)
  demea_strict_warnings(gui_dataset_regeneration_test)
  vtk_module_autoinit(TARGETS gui_dataset_regeneration_test MODULES ${VTK_LIBRARIES})
  add_test(NAME gui_dataset_regeneration_test
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:gui_dataset_regeneration_test>)
  set_tests_properties(gui_dataset_regeneration_test PROPERTIES TIMEOUT ${gui_timeout} FIXTURES_REQUIRED regeneration_bundle
    ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1;DEMEA_TEST_BUNDLE=${regen_dir}/hand-demea-8.demea;DEMEA_TEST_ORIGINAL_DATA=${regen_dir}/original")
endif()

# Session files killed mid-save, on a full disk and in a read-only folder (issue 17); plain
# GoogleTest, no X server: session_file.cpp does not touch a widget.
add_executable(gui_session_file_test session_file_test.cpp)
target_include_directories(gui_session_file_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
target_link_libraries(gui_session_file_test PRIVATE demea_studio_app GTest::gtest GTest::gtest_main)
demea_strict_warnings(gui_session_file_test)
gtest_discover_tests(gui_session_file_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${gui_timeout})

# Studio on a full disk (issue 17): an export and a session save past RLIMIT_FSIZE show a dialog,
# keep the previous files, and the window goes on working.
if(STUDIO_WITH_MODEL)
  demea_add_gui_test(gui_full_disk_test SOURCES full_disk_test.cpp)
endif()
