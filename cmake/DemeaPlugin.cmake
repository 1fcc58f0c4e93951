# demea_add_plugin(NAME name VERSION x.y SOURCES ... [LIBRARIES ...] [INCLUDES dirs...] [MODULE] [NO_INSTALL])
# Declares a format or data-source adapter (plugins/, or a test fixture). Its sources declare it with
# DEMEA_PLUGIN(register_function) (demea/plugin/plugin.hpp), which gets NAME and VERSION from here.
# INCLUDES: folders of headers the plugin offers to the code that links it (built in only).
#   built in (default): an object library linked into every program through demea_engine; it
#                       registers itself at static initialisation.
#   MODULE:             a shared module demea_plugin_<name>.demea-plugin.so in the build tree's
#                       plugin folder (DEMEA_BUILD_PLUGIN_DIR, else the current binary folder) and
#                       installed to lib/demea/plugins unless NO_INSTALL; programs load it at start.
#                       It uses only the engine's headers: every call into the engine goes through the
#                       interfaces it is handed.
set_property(GLOBAL PROPERTY DEMEA_PLUGIN_TARGETS "")
set_property(GLOBAL PROPERTY DEMEA_PLUGIN_LIBRARIES "")
function(demea_add_plugin)
  cmake_parse_arguments(P "MODULE;NO_INSTALL" "NAME;VERSION;OUTPUT_DIRECTORY" "SOURCES;LIBRARIES;INCLUDES" ${ARGN})
  if(NOT P_NAME OR NOT P_VERSION OR NOT P_SOURCES)
    message(FATAL_ERROR "demea_add_plugin needs NAME, VERSION and SOURCES")
  endif()
  set(target demea_plugin_${P_NAME})
  if(P_MODULE)
    add_library(${target} MODULE ${P_SOURCES})
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/engine/include)
    target_link_libraries(${target} PRIVATE Eigen3::Eigen ${P_LIBRARIES})
    target_compile_definitions(${target} PRIVATE DEMEA_PLUGIN_MODULE)
    if(P_OUTPUT_DIRECTORY)
      set(out ${P_OUTPUT_DIRECTORY})
    elseif(DEMEA_BUILD_PLUGIN_DIR)
      set(out ${DEMEA_BUILD_PLUGIN_DIR})
    else()
      set(out ${CMAKE_CURRENT_BINARY_DIR})
    endif()
    set_target_properties(${target} PROPERTIES PREFIX "" SUFFIX ".demea-plugin.so"
                          LIBRARY_OUTPUT_DIRECTORY ${out} CXX_VISIBILITY_PRESET hidden)
    if(NOT P_NO_INSTALL)
      install(TARGETS ${target} LIBRARY DESTINATION lib/demea/plugins)
    endif()
  else()
    add_library(${target} OBJECT ${P_SOURCES})
    target_link_libraries(${target} PUBLIC demea_core ${P_LIBRARIES})
    target_include_directories(${target} PUBLIC ${P_INCLUDES})  # headers the plugin offers its users
    set_property(GLOBAL APPEND PROPERTY DEMEA_PLUGIN_TARGETS ${target})
    set_property(GLOBAL APPEND PROPERTY DEMEA_PLUGIN_LIBRARIES ${P_LIBRARIES})  # for the shared engine
  endif()
  target_compile_definitions(${target} PRIVATE DEMEA_PLUGIN_NAME="${P_NAME}" DEMEA_PLUGIN_VERSION="${P_VERSION}")
  demea_strict_warnings(${target})
endfunction()
