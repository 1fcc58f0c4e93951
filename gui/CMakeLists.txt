# DEMEA Studio: Qt 6 widgets over the engine, VTK 9.1 for the 3D views. Debian's VTK ships its
# Qt module for Qt 5 only, so Studio hosts VTK through its own bridge (vtkbridge/).
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL Charts Svg)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor CommonTransforms FiltersCore FiltersSources
  FiltersGeneral RenderingCore RenderingOpenGL2 RenderingAnnotation RenderingFreeType
  InteractionStyle InteractionWidgets IOImage)

add_compile_options(${DEMEA_TSAN_OPTIONS})  # preset tsan
# Debian's OpenCV (a LibTorch dependency) loads Qt 5 beside Qt 6. An unoptimised build (preset asan)
# emits Qt 6's inline functions out of line; exported from a program, they were bound to Qt 5's
# calls of the same name (QByteArray::append crashed in Qt 5's start-up). Studio's static
# libraries keep their symbols out of the program's dynamic table, and the GUI tests' own objects
# (clang's UBSan links programs with --export-dynamic) mark inline functions hidden.
set(DEMEA_STUDIO_LINK_OPTIONS LINKER:--exclude-libs,libdemea_studio_app.a:libdemea_vtkbridge.a)
set(DEMEA_STUDIO_LINK_OPTIONS ${DEMEA_STUDIO_LINK_OPTIONS} PARENT_SCOPE)  # tests/gui
set(DEMEA_STUDIO_COMPILE_OPTIONS -fvisibility-inlines-hidden PARENT_SCOPE)  # tests/gui
add_link_options(${DEMEA_STUDIO_LINK_OPTIONS})
add_compile_options(-fvisibility-inlines-hidden)
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)

add_library(demea_vtkbridge STATIC vtkbridge/vtk_gl_widget.cpp vtkbridge/vtk_gl_widget.hpp)
target_include_directories(demea_vtkbridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/vtkbridge)
target_link_libraries(demea_vtkbridge PUBLIC Qt6::Widgets Qt6::OpenGL ${VTK_LIBRARIES})
demea_strict_warnings(demea_vtkbridge)

# The application as a library, so the GUI tests drive the very same widgets. Sources by role:
# app/ (main window, model session, command-line modes), app/dialogs/ (dialogs), app/panels/ (dock panels),
# app/views/ (3D view parts), app/workers/ (background threads), app/editing/ (editing state,
# undo commands, sessions, keyframes: no widgets), app/monkey/ (the --monkey random-action mode).
file(GLOB STUDIO_SOURCES CONFIGURE_DEPENDS app/*.cpp app/*.hpp app/dialogs/*.cpp app/dialogs/*.hpp
     app/panels/*.cpp app/panels/*.hpp app/views/*.cpp app/views/*.hpp app/workers/*.cpp app/workers/*.hpp
     app/editing/*.cpp app/editing/*.hpp app/monkey/*.cpp app/monkey/*.hpp)
list(REMOVE_ITEM STUDIO_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp)
# The model session is the only Studio code that calls demea::Model, which demea_nn implements;
# a build whose demea_nn does not define Model::load yet opens mesh files only.
set(STUDIO_WITH_MODEL OFF)
if(TARGET demea_nn)
  file(GLOB nn_sources ${PROJECT_SOURCE_DIR}/engine/src/nn/*.cpp)
  foreach(src ${nn_sources})
    file(READ ${src} text)
    if(text MATCHES "Model::load")
      set(STUDIO_WITH_MODEL ON)
    endif()
  endforeach()
endif()
set(STUDIO_WITH_MODEL ${STUDIO_WITH_MODEL} PARENT_SCOPE)  # the GUI tests need a model for the panels
if(NOT STUDIO_WITH_MODEL)
  message(STATUS "Studio: demea_nn does not implement demea::Model yet; bundles cannot be opened")
  # Everything that decodes or encodes needs a model.
  foreach(model_only model_session.cpp panels/interpolation_panel.cpp panels/interpolation_panel.hpp panels/transfer_panel.cpp
          panels/transfer_panel.hpp views/comparison_window.cpp views/comparison_window.hpp workers/character_build_job.cpp
          workers/character_build_job.hpp dialogs/new_character_model_dialog.cpp dialogs/new_character_model_dialog.hpp
          dialogs/loss_curve_chart.cpp dialogs/loss_curve_chart.hpp editing/edit_controller.cpp
          editing/edit_controller.hpp editing/session_manager.cpp editing/session_manager.hpp
          workers/solve_worker.cpp workers/solve_worker.hpp workers/latent_map_job.cpp workers/latent_map_job.hpp
          panels/latent_map_panel.cpp panels/latent_map_panel.hpp workers/image_frames.cpp workers/image_frames.hpp)
    list(REMOVE_ITEM STUDIO_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/app/${model_only})
  endforeach()
endif()
add_library(demea_studio_app STATIC ${STUDIO_SOURCES} ${DEMEA_RESOURCE_DIR}/icons/icons.qrc)
target_include_directories(demea_studio_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)
# Without the model library Studio needs only the geometry core, so it never waits on LibTorch.
if(STUDIO_WITH_MODEL)
  set(STUDIO_ENGINE demea_engine)
else()
  set(STUDIO_ENGINE demea_formats)
endif()
target_link_libraries(demea_studio_app PUBLIC demea_vtkbridge ${STUDIO_ENGINE} Qt6::Charts Qt6::Svg)
target_compile_definitions(demea_studio_app PUBLIC
  DEMEA_STUDIO_WITH_MODEL=$<BOOL:${STUDIO_WITH_MODEL}>)
demea_strict_warnings(demea_studio_app)
vtk_module_autoinit(TARGETS demea_studio_app MODULES ${VTK_LIBRARIES})

add_executable(demea-studio app/main.cpp)
target_link_libraries(demea-studio PRIVATE demea_studio_app)
# Sanitizer builds leave tensors to malloc, where ASan and TSan see every allocation and free.
target_compile_definitions(demea-studio PRIVATE
  DEMEA_STUDIO_SANITIZED=$<OR:$<BOOL:${DEMEA_SANITIZE}>,$<BOOL:${DEMEA_SANITIZE_THREAD}>>)
demea_strict_warnings(demea-studio)
vtk_module_autoinit(TARGETS demea-studio MODULES ${VTK_LIBRARIES})
install(TARGETS demea-studio RUNTIME DESTINATION bin)

# Build tool: rasterises the application icon for the hicolor theme (cmake/DemeaPackaging.cmake).
add_executable(demea-render-icon tools/render_svg_icon.cpp)
target_link_libraries(demea-render-icon PRIVATE Qt6::Gui Qt6::Svg)
demea_strict_warnings(demea-render-icon)
