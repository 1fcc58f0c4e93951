# Inter-Quake Model (IQM v2) reader: the Red Eclipse player body and its animation clips.
demea_add_plugin(NAME iqm VERSION 1.0 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/iqm_source.cpp)
