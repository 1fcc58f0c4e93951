# Developer tools for looking at generated data; built only where VTK is installed.
find_package(VTK 9.1 QUIET COMPONENTS CommonCore CommonDataModel FiltersCore IOImage RenderingCore
                                      RenderingOpenGL2 RenderingFreeType InteractionStyle)
if(VTK_FOUND)
  add_executable(render_dataset_png render_dataset_png.cpp)
  target_link_libraries(render_dataset_png PRIVATE demea_formats ${VTK_LIBRARIES})
  demea_strict_warnings(render_dataset_png)
  vtk_module_autoinit(TARGETS render_dataset_png MODULES ${VTK_LIBRARIES})
endif()

# The learned solver's plausibility over random drags (issue 11), run by hand.
if(TARGET demea_nn)
  add_executable(edit_plausibility edit_plausibility.cpp)
  target_link_libraries(edit_plausibility PRIVATE demea_engine)
  target_compile_definitions(edit_plausibility PRIVATE DEMEA_RESOURCE_DIR="${DEMEA_RESOURCE_DIR}")
  demea_strict_warnings(edit_plausibility)
endif()
