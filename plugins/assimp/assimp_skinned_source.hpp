#pragma once
// The built-in skinned-asset source: glTF/GLB, FBX, DAE and X through Assimp.
#include <memory>

#include "demea/data/skinned_asset.hpp"

namespace demea {

std::shared_ptr<SkinnedAssetSource> make_assimp_skinned_source();

}  // namespace demea
