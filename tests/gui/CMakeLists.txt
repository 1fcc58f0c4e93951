# Studio GUI tests: real widgets driven with QTest under a virtual X server (VTK needs GLX; Qt's
# offscreen platform cannot host a QOpenGLWidget). Rendered images are compared with baselines
# in baselines/; DEMEA_UPDATE_BASELINES=1 rewrites them.
find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
find_program(XVFB_RUN xvfb-run REQUIRED)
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
set_tests_properties(gui_studio_test PROPERTIES TIMEOUT 300 ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")

add_test(NAME gui_studio_selftest
         COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:demea-studio>
                 --selftest ${CMAKE_CURRENT_BINARY_DIR}/selftest)
set_tests_properties(gui_studio_selftest PROPERTIES TIMEOUT 300 ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")

# The model panels need a real bundle: a fixture generates a small hand dataset and trains one
# epoch on 40 samples (about 15 s), and the panel test uses it.
if(TARGET demea AND STUDIO_WITH_MODEL)
  set(tiny_dir ${CMAKE_CURRENT_BINARY_DIR}/tiny)
  add_test(NAME gui_tiny_bundle
           COMMAND sh -c "rm -rf '${tiny_dir}' && '$<TARGET_FILE:demea>' data hand --count 120 --seed 3 --out '${tiny_dir}/hand' && '$<TARGET_FILE:demea>' train --data '${tiny_dir}/hand' --template '${tiny_dir}/hand/template.ply' --model demea --latent 8 --epochs 1 --threads 1 --max-samples 40 --seed 1 --out '${tiny_dir}/hand-demea-8.demea'")
  set_tests_properties(gui_tiny_bundle PROPERTIES FIXTURES_SETUP tiny_bundle TIMEOUT 300)
  add_executable(gui_panels_test panels_test.cpp)
  set_target_properties(gui_panels_test PROPERTIES AUTOMOC ON)
  target_link_libraries(gui_panels_test PRIVATE demea_studio_app Qt6::Test)
  demea_strict_warnings(gui_panels_test)
  vtk_module_autoinit(TARGETS gui_panels_test MODULES ${VTK_LIBRARIES})
  add_test(NAME gui_panels_test
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:gui_panels_test>)
  set_tests_properties(gui_panels_test PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED tiny_bundle
    ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1;DEMEA_TEST_BUNDLE=${tiny_dir}/hand-demea-8.demea;DEMEA_TEST_DATA=${tiny_dir}/hand")
  # The Latent map dock (issue 16) on the same bundle, and its hover frame time over 50,000 points.
  add_executable(gui_latent_map_test latent_map_test.cpp)
  set_target_properties(gui_latent_map_test PROPERTIES AUTOMOC ON)
  target_link_libraries(gui_latent_map_test PRIVATE demea_studio_app Qt6::Test)
  demea_strict_warnings(gui_latent_map_test)
  vtk_module_autoinit(TARGETS gui_latent_map_test MODULES ${VTK_LIBRARIES})
  add_test(NAME gui_latent_map_test
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:gui_latent_map_test>)
  set_tests_properties(gui_latent_map_test PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED tiny_bundle
    ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1;DEMEA_TEST_BUNDLE=${tiny_dir}/hand-demea-8.demea;DEMEA_TEST_DATA=${tiny_dir}/hand")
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
  set_tests_properties(gui_editing_test PROPERTIES TIMEOUT 300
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
  set_tests_properties(gui_character_test PROPERTIES TIMEOUT 300
    ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")
endif()

# A model whose test set is missing (issue 13): the fixture trains a small bundle, then moves its
# dataset away; the test regenerates it from the bundle's provenance.
if(TARGET demea AND STUDIO_WITH_MODEL)
  set(regen_dir ${CMAKE_CURRENT_BINARY_DIR}/regeneration)
  add_test(NAME gui_regeneration_bundle
           COMMAND sh -c "rm -rf '${regen_dir}' && '$<TARGET_FILE:demea>' data hand --count 60 --seed 5 --identities 2 --out '${regen_dir}/hand' && '$<TARGET_FILE:demea>' train --data '${regen_dir}/hand' --template '${regen_dir}/hand/template.ply' --model demea --latent 8 --epochs 1 --threads 1 --max-samples 20 --seed 1 --out '${regen_dir}/hand-demea-8.demea' && mv '${regen_dir}/hand' '${regen_dir}/original'")
  set_tests_properties(gui_regeneration_bundle PROPERTIES FIXTURES_SETUP regeneration_bundle TIMEOUT 300)
  add_executable(gui_dataset_regeneration_test dataset_regeneration_test.cpp)
  set_target_properties(gui_dataset_regeneration_test PROPERTIES AUTOMOC ON)
  target_link_libraries(gui_dataset_regeneration_test PRIVATE demea_studio_app Qt6::Test)
  demea_strict_warnings(gui_dataset_regeneration_test)
  vtk_module_autoinit(TARGETS gui_dataset_regeneration_test MODULES ${VTK_LIBRARIES})
  add_test(NAME gui_dataset_regeneration_test
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:gui_dataset_regeneration_test>)
  set_tests_properties(gui_dataset_regeneration_test PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED regeneration_bundle
    ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1;DEMEA_TEST_BUNDLE=${regen_dir}/hand-demea-8.demea;DEMEA_TEST_ORIGINAL_DATA=${regen_dir}/original")
endif()
