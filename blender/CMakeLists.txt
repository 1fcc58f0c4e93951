# The Blender add-on (blender/demea_addon): installed by python3-demea into Blender's system add-on
# folder (Debian's Blender 3.4 reads /usr/share/blender/scripts/addons), and zipped into
# build/blender/demea_addon.zip for other Blender builds (Preferences > Add-ons > Install), which
# also need the module demea on their sys.path.
set(addon_files __init__.py core.py ui.py)
set(zip ${CMAKE_BINARY_DIR}/blender/demea_addon.zip)
list(TRANSFORM addon_files PREPEND demea_addon/ OUTPUT_VARIABLE addon_relative)
list(TRANSFORM addon_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/demea_addon/ OUTPUT_VARIABLE addon_sources)
add_custom_command(OUTPUT ${zip}
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/blender
                   COMMAND ${CMAKE_COMMAND} -E chdir ${CMAKE_CURRENT_SOURCE_DIR}
                           ${CMAKE_COMMAND} -E tar cf ${zip} --format=zip ${addon_relative}
                   DEPENDS ${addon_sources} VERBATIM)
add_custom_target(demea_blender_addon ALL DEPENDS ${zip})
install(FILES ${addon_sources} DESTINATION share/blender/scripts/addons/demea_addon COMPONENT python)
install(FILES ${zip} DESTINATION share/demea/blender COMPONENT python)
