# `cpack -G DEB` in a build folder makes demea-studio_<version>_amd64.deb with the CLI, Studio,
# the desktop file and the shipped resources. Dependencies are the Debian 12 runtime packages.
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "demea-studio")
set(CPACK_PACKAGE_VENDOR "DEMEA Studio developers")
set(CPACK_PACKAGE_CONTACT "DEMEA Studio developers <demea@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Deep mesh autoencoders with an embedded deformation layer: library, CLI and desktop tool")
set(CPACK_DEBIAN_PACKAGE_SECTION "graphics")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/resources/ DESTINATION share/demea
        PATTERN "*.md" EXCLUDE)
include(CPack)
