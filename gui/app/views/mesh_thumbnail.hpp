#pragma once
// A small picture of a mesh without a 3D view: front orthographic projection (looking down -z),
// flat shading from a light at the camera, triangles drawn back to front. Fast enough (about a
// millisecond for a few thousand triangles) for the latent map's hover card; safe off the GUI thread.
#include <QImage>

#include "demea/geometry/mesh.hpp"

namespace demea::studio {

QImage render_mesh_thumbnail(const Vertices& V, const Faces& F, int size);

}  // namespace demea::studio
