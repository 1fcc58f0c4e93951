# Shared plugin modules the plugin tests load: a working one and one built for another interface
# version. They go to a folder of their own, never into the programs' plugin folder.
set(DEMEA_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/modules PARENT_SCOPE)
demea_add_plugin(NAME test_vtk VERSION 0.3 MODULE NO_INSTALL OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/modules
                 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vtk_writer.cpp)
demea_add_plugin(NAME test_wrong_interface VERSION 0.3 MODULE NO_INSTALL
                 OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/modules
                 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vtk_writer.cpp)
target_compile_definitions(demea_plugin_test_wrong_interface PRIVATE DEMEA_TEST_WRONG_INTERFACE)
