# libdemea: the engine. Two static parts so that geometry work never waits on LibTorch:
#   demea_core  src/geometry (meshes, simplification, skinning, metrics), src/template (hierarchy,
#               ED graph, spirals), src/io (mesh, sequence and tensor files, exporters), src/data
#               (datasets, generators, importers), src/edit, src/render, src/plugin, and src/core
#               (evaluation, latent tools, process settings, help pages)
#   demea_nn    networks, EDL, training, evaluation, bundles (the only code that includes torch)
# demea_engine (top level) links both plus every declared plugin.
file(GLOB DEMEA_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp
                                            ${CMAKE_CURRENT_SOURCE_DIR}/src/data/*.cpp
                                            ${CMAKE_CURRENT_SOURCE_DIR}/src/template/*.cpp
                                            ${CMAKE_CURRENT_SOURCE_DIR}/src/geometry/*.cpp
                                            ${CMAKE_CURRENT_SOURCE_DIR}/src/edit/*.cpp
                                            ${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.cpp
                                            ${CMAKE_CURRENT_SOURCE_DIR}/src/render/*.cpp
                                            ${CMAKE_CURRENT_SOURCE_DIR}/src/plugin/*.cpp)
add_library(demea_core STATIC ${DEMEA_CORE_SOURCES})
target_include_directories(demea_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
find_package(OpenMesh REQUIRED)
find_package(OpenMP REQUIRED)
# Bullet soft bodies drive the cloth generator (single precision, Debian libbullet-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
find_package(HDF5 REQUIRED COMPONENTS C)  # DFaust registrations (data import-dfaust)
find_package(PNG REQUIRED)  # rendered depth and RGB images (render/, Debian libpng-dev)
target_link_libraries(demea_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                                 PRIVATE OpenMeshCore OpenMP::OpenMP_CXX cholmod
                                         PkgConfig::BULLET hdf5::hdf5 PNG::PNG ${CMAKE_DL_LIBS})
target_compile_definitions(demea_core PUBLIC DEMEA_VERSION="${PROJECT_VERSION}"
                                             _USE_MATH_DEFINES)
# CHOLMOD (Debian libsuitesparse-dev) factorises free ED's Schur complement (edit/sparse_cholesky).
target_include_directories(demea_core SYSTEM PRIVATE /usr/include/suitesparse)
demea_strict_warnings(demea_core)

file(GLOB DEMEA_NN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/nn/*.cpp
                                          ${CMAKE_CURRENT_SOURCE_DIR}/src/pipeline/*.cpp
                                          ${CMAKE_CURRENT_SOURCE_DIR}/src/reconstruct/*.cpp
                                          ${CMAKE_CURRENT_SOURCE_DIR}/src/edit/nn/*.cpp)
if(DEMEA_NN_SOURCES)
  find_package(Torch REQUIRED)
  add_library(demea_nn STATIC ${DEMEA_NN_SOURCES})
  target_include_directories(demea_nn PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  # Torch stays PRIVATE: nothing outside engine/src/nn ever sees its headers.
  target_link_libraries(demea_nn PUBLIC demea_core PRIVATE ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX ${CMAKE_DL_LIBS})
  # Distributed training: LibTorch's c10d Gloo backend, whose header is empty without the define
  # and includes Gloo's headers (Debian's libgloo-dev; the code itself is in libtorch_cpu).
  find_path(GLOO_INCLUDE_DIR gloo/config.h)
  if(NOT GLOO_INCLUDE_DIR)
    message(FATAL_ERROR "gloo/config.h not found: install libgloo-dev (packaging/install-deps.sh)")
  endif()
  target_compile_definitions(demea_nn PRIVATE USE_C10D_GLOO)
  demea_strict_warnings(demea_nn)
endif()
