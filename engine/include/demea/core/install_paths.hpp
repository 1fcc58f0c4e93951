#pragma once
// Where DEMEA finds the files it ships (the hand asset, the demo models, plugins), found from the
// running program so that a copy installed under any prefix works: no path is compiled in.
//   installed:  /opt/x/bin/demea        -> prefix /opt/x, resources /opt/x/share/demea
//   build tree: build/engine/cli/demea  -> prefix build/ (CMake links build/share/demea to resources/)
#include <string>

namespace demea {

// The install prefix of the running program: the nearest folder above the folder of
// /proc/self/exe that holds share/demea. Throws demea::Error naming the program when there is none.
std::string install_prefix();

// DEMEA_RESOURCE_DIR when that environment variable is set and not empty, else
// install_prefix()/share/demea. The folder holds hand/, models/ and icons/.
std::string resource_dir();

// install_prefix()/lib/demea/plugins: where the shared plugin modules are installed (the build tree
// puts them in the same place under the build folder). Extra folders on DEMEA_PLUGIN_PATH are the
// plugin loader's to add.
std::string plugin_dir();

}  // namespace demea
