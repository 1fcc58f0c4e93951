find_package(benchmark REQUIRED)
# Each bench_*.cpp is one Google Benchmark program; run them by hand or through `demea bench`.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_sources})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/../support/test_meshes.cpp)
  target_include_directories(${stem} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
  target_link_libraries(${stem} PRIVATE demea_engine benchmark::benchmark)
  target_compile_definitions(${stem} PRIVATE DEMEA_RESOURCE_DIR="${DEMEA_RESOURCE_DIR}")
  demea_strict_warnings(${stem})
  # The network, editing and image benchmarks build networks from demea_nn's private layers directly, so
  # they see torch and engine/src.
  if(stem MATCHES "^bench_(nn|edit|image)$" AND TARGET demea_nn)
    find_package(Torch REQUIRED)
    target_include_directories(${stem} PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
    target_link_libraries(${stem} PRIVATE ${TORCH_LIBRARIES})
    target_compile_definitions(${stem} PRIVATE DEMEA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endforeach()
