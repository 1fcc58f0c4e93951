# glTF 2.0 writers: meshes in metres, animations as morph targets or baked keyframes.
demea_add_plugin(NAME gltf VERSION 1.0
                 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/gltf_formats.cpp ${CMAKE_CURRENT_SOURCE_DIR}/gltf_writer.cpp)
