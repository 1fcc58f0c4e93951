# OBJ, PLY and OFF through the engine's own codecs (exact doubles, the file's vertex order), and
# folders of OBJ frames.
demea_add_plugin(NAME native VERSION 1.0 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/native_formats.cpp)
