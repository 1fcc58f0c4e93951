# demea_add_plugin(NAME name SOURCES ... [LIBRARIES ...])
# Declares a format or data-source adapter under plugins/. Each plugin is a static library that
# registers itself with the engine's registry; demea_plugins links every declared plugin.
set_property(GLOBAL PROPERTY DEMEA_PLUGIN_TARGETS "")
function(demea_add_plugin)
  cmake_parse_arguments(P "" "NAME" "SOURCES;LIBRARIES" ${ARGN})
  set(target demea_plugin_${P_NAME})
  add_library(${target} OBJECT ${P_SOURCES})
  target_link_libraries(${target} PUBLIC demea_core ${P_LIBRARIES})
  demea_strict_warnings(${target})
  set_property(GLOBAL APPEND PROPERTY DEMEA_PLUGIN_TARGETS ${target})
endfunction()
