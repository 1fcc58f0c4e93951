# Assimp 5.2: every mesh format it imports, rigged characters (glTF, FBX, DAE, X), Collada and STL
# export.
demea_add_plugin(NAME assimp VERSION 1.0
                 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/assimp_formats.cpp ${CMAKE_CURRENT_SOURCE_DIR}/assimp_reader.cpp
                         ${CMAKE_CURRENT_SOURCE_DIR}/assimp_skinned_source.cpp ${CMAKE_CURRENT_SOURCE_DIR}/assimp_export.cpp
                 LIBRARIES assimp::assimp)
