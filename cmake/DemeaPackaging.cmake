# Installation and the Debian packages. `cpack -G DEB` in a build folder makes
#   demea-studio_<version>_amd64.deb      component runtime: programs, plugins, resources, desktop
#                                          integration (desktop file, AppStream, icons, MIME), man pages
#   demea-studio-dev_<version>_amd64.deb  component dev: libdemea.so, public headers, CMake package
#                                          config (find_package(demea) -> demea::engine)
#   python3-demea_<version>_amd64.deb     component python: the module demea and its stub in
#                                          dist-packages, the Blender add-on (python/, blender/)
# Dependencies come from dpkg-shlibdeps. Installed programs find their files relative to
# themselves (demea/core/install_paths.hpp), so the packages work under any prefix.
include(CMakePackageConfigHelpers)

# --- runtime: resources -----------------------------------------------------------------------
install(DIRECTORY ${DEMEA_RESOURCE_DIR}/hand ${DEMEA_RESOURCE_DIR}/models
        DESTINATION ${DEMEA_INSTALL_RESOURCE_DIR} COMPONENT runtime
        PATTERN "regenerate.sh" EXCLUDE PATTERN "*.loss.csv" EXCLUDE PATTERN "*.ckpt" EXCLUDE)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/copyright DESTINATION share/doc/demea-studio COMPONENT runtime)

# --- runtime: desktop integration -------------------------------------------------------------
set(DEMEA_APP_ID io.github.demea_studio.Studio)
set(DEMEA_HOMEPAGE_URL "https://github.com/demea-studio/demea-studio" CACHE STRING
    "Project home page, for the AppStream metainfo and the package")
set(DEMEA_SCREENSHOT_URL "https://raw.githubusercontent.com/demea-studio/demea-studio/main/docs/images" CACHE STRING
    "Folder URL of docs/images, for the AppStream screenshots")
set(desktop_dir ${PROJECT_SOURCE_DIR}/packaging/desktop)
configure_file(${desktop_dir}/demea-studio.metainfo.xml.in ${CMAKE_BINARY_DIR}/${DEMEA_APP_ID}.metainfo.xml @ONLY)
install(FILES ${desktop_dir}/${DEMEA_APP_ID}.desktop DESTINATION share/applications COMPONENT runtime)
install(FILES ${CMAKE_BINARY_DIR}/${DEMEA_APP_ID}.metainfo.xml DESTINATION share/metainfo COMPONENT runtime)
install(FILES ${desktop_dir}/demea-studio-mime.xml DESTINATION share/mime/packages COMPONENT runtime)
install(FILES ${DEMEA_RESOURCE_DIR}/icons/demea-studio.svg
        DESTINATION share/icons/hicolor/scalable/apps COMPONENT runtime)
if(TARGET demea-render-icon)
  set(icon_pngs)
  foreach(size 16 24 32 48 64 128 256 512)
    set(png ${CMAKE_BINARY_DIR}/icons/hicolor/${size}x${size}/apps/demea-studio.png)
    add_custom_command(OUTPUT ${png}
                       COMMAND demea-render-icon ${DEMEA_RESOURCE_DIR}/icons/demea-studio.svg ${size} ${png}
                       DEPENDS demea-render-icon ${DEMEA_RESOURCE_DIR}/icons/demea-studio.svg VERBATIM)
    list(APPEND icon_pngs ${png})
  endforeach()
  add_custom_target(demea_icons ALL DEPENDS ${icon_pngs})
  install(DIRECTORY ${CMAKE_BINARY_DIR}/icons/hicolor DESTINATION share/icons COMPONENT runtime)
endif()

# --- runtime: man pages, from the programs' own --help text -----------------------------------
set(man_pages)
foreach(program demea demea-studio)
  if(TARGET ${program})
    set(page ${CMAKE_BINARY_DIR}/man/${program}.1)
    add_custom_command(OUTPUT ${page} COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/man
                       COMMAND sh -c "\"$1\" --man > \"$2.tmp\" && mv \"$2.tmp\" \"$2\"" sh $<TARGET_FILE:${program}> ${page}
                       DEPENDS ${program} VERBATIM)
    list(APPEND man_pages ${page})
  endif()
endforeach()
add_custom_target(demea_man_pages ALL DEPENDS ${man_pages})
install(FILES ${man_pages} DESTINATION share/man/man1 COMPONENT runtime)

# --- dev: the engine as one shared library with a CMake package config ------------------------
if(TARGET demea_nn)
  add_library(demea_shared SHARED)
  add_library(demea::engine ALIAS demea_shared)
  set_target_properties(demea_shared PROPERTIES OUTPUT_NAME demea EXPORT_NAME engine
                        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  get_property(plugin_targets GLOBAL PROPERTY DEMEA_PLUGIN_TARGETS)
  foreach(plugin ${plugin_targets})
    target_sources(demea_shared PRIVATE $<TARGET_OBJECTS:${plugin}>)
  endforeach()
  get_property(plugin_libraries GLOBAL PROPERTY DEMEA_PLUGIN_LIBRARIES)
  target_link_libraries(demea_shared PRIVATE ${plugin_libraries})
  # Every object of the static parts goes in, so plugins' self-registration survives the link.
  # (Raw flags: demea_nn links demea_core again, which CMake's WHOLE_ARCHIVE feature rejects.)
  target_link_libraries(demea_shared PRIVATE -Wl,--whole-archive $<TARGET_FILE:demea_core> $<TARGET_FILE:demea_nn>
                        -Wl,--no-whole-archive demea_nn PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
  target_include_directories(demea_shared PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/engine/include>
                                                 $<INSTALL_INTERFACE:include>)
  target_compile_definitions(demea_shared INTERFACE DEMEA_VERSION="${PROJECT_VERSION}" _USE_MATH_DEFINES)
  target_link_options(demea_shared PRIVATE -Wl,--no-undefined)
  install(TARGETS demea_shared EXPORT demeaTargets
          LIBRARY DESTINATION lib COMPONENT dev NAMELINK_COMPONENT dev)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/engine/include/demea DESTINATION include COMPONENT dev)
  install(EXPORT demeaTargets NAMESPACE demea:: DESTINATION lib/cmake/demea COMPONENT dev)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/packaging/cmake/demeaConfig.cmake.in
                                ${CMAKE_BINARY_DIR}/demeaConfig.cmake INSTALL_DESTINATION lib/cmake/demea)
  write_basic_package_version_file(${CMAKE_BINARY_DIR}/demeaConfigVersion.cmake COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_BINARY_DIR}/demeaConfig.cmake ${CMAKE_BINARY_DIR}/demeaConfigVersion.cmake
          DESTINATION lib/cmake/demea COMPONENT dev)
endif()

# --- the packages -----------------------------------------------------------------------------
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "demea-studio")
set(CPACK_PACKAGE_VENDOR "DEMEA Studio developers")
set(CPACK_PACKAGE_CONTACT "DEMEA Studio developers <demea@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Deep mesh autoencoders with an embedded deformation layer: CLI and desktop tool")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_STRIP_FILES ON)  # no debug info, so no build or source path in the installed files
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
if(TARGET demea_python)
  list(APPEND CPACK_COMPONENTS_ALL python)
endif()
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION "graphics")
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE ${DEMEA_HOMEPAGE_URL})
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME "demea-studio")
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION
    "Deep mesh autoencoders with an embedded deformation layer: CLI and desktop tool\n"
    "The demea command line trains and evaluates mesh autoencoders; DEMEA Studio explores,\n"
    "compares and edits their latent spaces. Ships demo models of a body character, a hand, a face and a cloth.")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME "demea-studio-dev")
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION "libdevel")
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libeigen3-dev (>= 3.4), nlohmann-json3-dev (>= 3)")
set(CPACK_DEBIAN_DEV_DESCRIPTION
    "DEMEA engine library for C++ developers\n"
    "libdemea.so, its public headers and a CMake package config: find_package(demea) and\n"
    "target_link_libraries(app demea::engine).")
set(CPACK_DEBIAN_PYTHON_PACKAGE_NAME "python3-demea")
set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION "python")
# The module is built for Debian 12's Python 3.11 (its file name says so); shlibdeps adds the rest.
set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS "python3 (>= 3.11), python3 (<< 3.12), python3-numpy")
set(CPACK_DEBIAN_PYTHON_PACKAGE_SUGGESTS "blender (>= 3.4)")
set(CPACK_DEBIAN_PYTHON_DESCRIPTION
    "DEMEA mesh autoencoders for Python and Blender\n"
    "import demea: load .demea bundles, encode and decode meshes as NumPy arrays, build templates,\n"
    "evaluate on datasets, solve handle edits and export meshes and animations. Also the DEMEA\n"
    "Blender add-on: latent sliders, interpolation, baking and handle editing in the N sidebar.")
set(CPACK_COMPONENT_PYTHON_DESCRIPTION "${CPACK_DEBIAN_PYTHON_DESCRIPTION}")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION "${CPACK_DEBIAN_RUNTIME_DESCRIPTION}")
set(CPACK_COMPONENT_DEV_DESCRIPTION "${CPACK_DEBIAN_DEV_DESCRIPTION}")
include(CPack)
