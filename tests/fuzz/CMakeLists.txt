# libFuzzer targets for every file reader a user can point at (issue 17), built with
# -DDEMEA_FUZZ=ON under clang: cmake --preset fuzz && cmake --build --preset fuzz && ctest --preset fuzz
# (label fuzz: makes the generated seeds, then runs each target DEMEA_FUZZ_SECONDS). Seed corpora:
#   seeds/<target>/       small hand-made files, committed
#   assimp-testmodels     Debian's test models of the same format, copied at configure time
#   demea_fuzz_seeds      files the engine's own writers make (a bundle, a template, a dataset...)
# Findings land in build/fuzz/fuzz-artifacts/; every one fixed becomes a test in tests/unit.
set(DEMEA_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz target runs under ctest")
set(seed_root ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set(generated_root ${CMAKE_CURRENT_BINARY_DIR}/generated-seeds)
set(corpus_root ${CMAKE_CURRENT_BINARY_DIR}/corpus)
set(artifact_root ${CMAKE_CURRENT_BINARY_DIR}/fuzz-artifacts)
set(assimp_models /usr/share/assimp/models)  # Debian assimp-testmodels
add_custom_target(demea_fuzzers)

# The readers get -O1 and coverage instrumentation (everything else stays at the preset's -O0 with
# ASan and UBSan, which halves the build): libFuzzer steers by the coverage of these files.
set(reader_options -O1 -gline-tables-only -fsanitize=fuzzer-no-link)
set(core_readers io/tensor_file.cpp template/template.cpp geometry/mesh.cpp io/mesh_io.cpp io/mesh_io_ply.cpp
    io/mesh_io_text.cpp data/dataset.cpp data/dataset_npy.cpp data/skinned_asset.cpp)
list(TRANSFORM core_readers PREPEND ${PROJECT_SOURCE_DIR}/engine/src/)
set_source_files_properties(${core_readers} TARGET_DIRECTORY demea_core PROPERTIES COMPILE_OPTIONS "${reader_options}")
set_source_files_properties(${PROJECT_SOURCE_DIR}/engine/src/nn/bundle.cpp ${PROJECT_SOURCE_DIR}/engine/src/nn/model.cpp
                            ${PROJECT_SOURCE_DIR}/engine/src/nn/training.cpp
                            TARGET_DIRECTORY demea_nn PROPERTIES COMPILE_OPTIONS "${reader_options}")
set_source_files_properties(${PROJECT_SOURCE_DIR}/plugins/iqm/iqm_source.cpp TARGET_DIRECTORY demea_plugin_iqm
                            PROPERTIES COMPILE_OPTIONS "${reader_options}")

add_executable(demea_fuzz_seeds make_fuzz_seeds.cpp ${PROJECT_SOURCE_DIR}/tests/support/test_meshes.cpp)
target_include_directories(demea_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(demea_fuzz_seeds PRIVATE demea_engine)
add_dependencies(demea_fuzzers demea_fuzz_seeds)
add_test(NAME fuzz_seeds COMMAND demea_fuzz_seeds ${generated_root})
set_tests_properties(fuzz_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_seeds TIMEOUT 300)

# demea_add_fuzzer(name SOURCES ... LIBS ... [DEFINES ...] [DICT file] [MAX_LEN bytes] [ASSIMP globs...])
# Target demea_fuzz_<name>; ctest fuzz_<name> runs it DEMEA_FUZZ_SECONDS over its seeds, with a fixed
# random seed so that a CI run can be repeated (longer runs by hand take any seed).
function(demea_add_fuzzer name)
  cmake_parse_arguments(F "" "DICT;MAX_LEN" "SOURCES;LIBS;DEFINES;ASSIMP;INCLUDES" ${ARGN})
  set(target demea_fuzz_${name})
  add_executable(${target} ${F_SOURCES})
  target_link_libraries(${target} PRIVATE ${F_LIBS})
  target_compile_options(${target} PRIVATE ${reader_options})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${F_INCLUDES})
  target_compile_definitions(${target} PRIVATE ${F_DEFINES})
  demea_strict_warnings(${target})
  add_dependencies(demea_fuzzers ${target})

  set(seeds ${seed_root}/${name})
  file(REMOVE_RECURSE ${seeds})
  file(MAKE_DIRECTORY ${seeds} ${corpus_root}/${name} ${artifact_root})
  file(GLOB committed ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name}/*)
  set(copied ${committed})
  foreach(pattern ${F_ASSIMP})
    file(GLOB found ${assimp_models}/${pattern})
    foreach(model ${found})
      file(SIZE ${model} bytes)
      if(bytes LESS_EQUAL F_MAX_LEN)
        list(APPEND copied ${model})
      endif()
    endforeach()
  endforeach()
  foreach(seed ${copied})
    get_filename_component(parent ${seed} DIRECTORY)
    get_filename_component(parent ${parent} NAME)
    get_filename_component(file_name ${seed} NAME)
    configure_file(${seed} ${seeds}/${parent}-${file_name} COPYONLY)
  endforeach()
  set(dict_option "")
  if(F_DICT)
    set(dict_option -dict=${CMAKE_CURRENT_SOURCE_DIR}/dict/${F_DICT})
  endif()
  add_test(NAME fuzz_${name}
           COMMAND $<TARGET_FILE:${target}> -seed=1 -max_total_time=${DEMEA_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2560
                   -max_len=${F_MAX_LEN} -print_final_stats=1 ${dict_option}
                   -artifact_prefix=${artifact_root}/${name}- ${corpus_root}/${name} ${seeds} ${generated_root}/${name})
  set(corpus_folders ${corpus_folders} ${corpus_root}/${name} ${generated_root}/${name} PARENT_SCOPE)
  math(EXPR timeout "${DEMEA_FUZZ_SECONDS} + 120")
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_seeds TIMEOUT ${timeout}
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1")
endfunction()

demea_add_fuzzer(tensor_file SOURCES fuzz_tensor_file.cpp LIBS demea_core DICT safetensors.dict MAX_LEN 262144)
demea_add_fuzzer(bundle SOURCES fuzz_bundle.cpp LIBS demea_engine DICT safetensors.dict MAX_LEN 262144)
demea_add_fuzzer(npy SOURCES fuzz_npy.cpp LIBS demea_core DICT npy.dict MAX_LEN 32768)
foreach(format ply obj off)
  string(TOUPPER ${format} folder)
  demea_add_fuzzer(${format} SOURCES fuzz_mesh_reader.cpp LIBS demea_core INCLUDES ${PROJECT_SOURCE_DIR}/engine/src
                   DEFINES DEMEA_FUZZ_EXTENSION=".${format}" DEMEA_FUZZ_READER=read_${format}
                   DICT ${format}.dict MAX_LEN 65536 ASSIMP ${folder}/*.${format} invalid/*.${format})
endforeach()
demea_add_fuzzer(iqm SOURCES fuzz_iqm.cpp LIBS demea_core $<TARGET_OBJECTS:demea_plugin_iqm>
                 MAX_LEN 300000 ASSIMP IQM/*.iqm)
demea_add_fuzzer(dataset_meta SOURCES fuzz_dataset_meta.cpp LIBS demea_core DICT json.dict MAX_LEN 16384)

# Studio's session files: session_file.cpp and the snapshot values it stores, with QtCore (its
# only Qt use is QFile and QCryptographicHash for the bundle's SHA-256).
find_package(Qt6 6.4 REQUIRED COMPONENTS Core)
demea_add_fuzzer(session_file SOURCES fuzz_session_file.cpp ${PROJECT_SOURCE_DIR}/gui/app/editing/session_file.cpp
                 ${PROJECT_SOURCE_DIR}/gui/app/editing/edit_snapshot.cpp
                 LIBS demea_core Qt6::Core INCLUDES ${PROJECT_SOURCE_DIR}/gui/app DICT json.dict MAX_LEN 16384)

# libFuzzer needs every corpus folder it is given to exist (the first, written to, and the seeds).
add_test(NAME fuzz_corpus_folders COMMAND ${CMAKE_COMMAND} -E make_directory ${corpus_folders} ${artifact_root})
set_tests_properties(fuzz_corpus_folders PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_seeds)
