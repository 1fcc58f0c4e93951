# PC2 and MDD vertex caches (point_cache.hpp also reads them back, for tests and tools).
demea_add_plugin(NAME pointcache VERSION 1.0
                 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pointcache_formats.cpp ${CMAKE_CURRENT_SOURCE_DIR}/point_cache.cpp
                 INCLUDES ${CMAKE_CURRENT_SOURCE_DIR})
