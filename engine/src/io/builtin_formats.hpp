#pragma once
#include "demea/plugin.hpp"

namespace demea::detail {

// The formats the engine itself provides, registered as the built-in plugin "demea-formats":
// readers OBJ, PLY, OFF (native) and everything Assimp imports; mesh writers OBJ, PLY (native),
// GLB, glTF, FBX, DAE, STL; animation writers GLB, glTF, PC2, MDD (each with its base mesh as OBJ
// beside it) and numbered OBJ frames in a folder; the Assimp skinned-asset source.
void register_builtin_formats(PluginRegistrar& registrar);

}  // namespace demea::detail
