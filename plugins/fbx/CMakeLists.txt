# Binary FBX 7.4 meshes for Blender, Maya, Unity and Unreal, with the file's axes and unit declared.
demea_add_plugin(NAME fbx VERSION 1.0
                 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fbx_writer.cpp ${CMAKE_CURRENT_SOURCE_DIR}/fbx_document.cpp)
