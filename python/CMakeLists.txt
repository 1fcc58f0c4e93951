# The Python module `demea` (pybind11 over the public engine API) and its type stub, built into
# ${CMAKE_BINARY_DIR}/python (PYTHONPATH for the tests) and installed by the python3-demea package
# into Debian's dist-packages. Built for Debian's /usr/bin/python3, the interpreter the package
# targets (and Blender 3.4's); DEMEA_PYTHON_EXECUTABLE names another.
set(DEMEA_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
set(Python_EXECUTABLE ${DEMEA_PYTHON_EXECUTABLE})
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(out ${CMAKE_BINARY_DIR}/python)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(OUTPUT ${generated}/cli_help.hpp
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${generated}
                   COMMAND ${CMAKE_COMMAND} -DDEMEA=$<TARGET_FILE:demea> -DOUT=${generated}/cli_help.hpp
                           -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_help.cmake
                   DEPENDS demea ${CMAKE_CURRENT_SOURCE_DIR}/cli_help.cmake VERBATIM)

pybind11_add_module(demea_python NO_EXTRAS module.cpp model_bindings.cpp data_bindings.cpp ${generated}/cli_help.hpp)
set_target_properties(demea_python PROPERTIES OUTPUT_NAME demea LIBRARY_OUTPUT_DIRECTORY ${out})
target_include_directories(demea_python PRIVATE ${generated})
target_link_libraries(demea_python PRIVATE demea_engine)
demea_strict_warnings(demea_python)
add_custom_command(TARGET demea_python POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/demea.pyi ${out}/demea.pyi)

install(TARGETS demea_python LIBRARY DESTINATION lib/python3/dist-packages COMPONENT python)
install(FILES demea.pyi DESTINATION lib/python3/dist-packages COMPONENT python)
