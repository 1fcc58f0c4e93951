#pragma once
// Assimp 5.2's binary FBX exporter (version 7500) ends some nodes that have children without the
// 25-byte null record FBX requires after a child list (CreationTimeStamp, Properties70, ...), so
// Blender's importer rejects its files ("failed to read nested block sentinel"). This rewrites such
// a file with every child list terminated and every end offset recomputed; the content is unchanged.
#include <string>
#include <vector>

namespace demea::detail {

// Throws demea::Error naming `where` when `bytes` is not a binary FBX 7500+ file or a record runs
// past the end.
std::vector<char> terminate_fbx_child_lists(const std::vector<char>& bytes, const std::string& where);

}  // namespace demea::detail
