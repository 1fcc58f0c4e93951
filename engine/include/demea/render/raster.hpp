#pragma once
// A z-buffer rasteriser: which triangle each pixel sees and where, with no X server, no OpenGL
// and no GUI library, deterministic to the bit for the same input.
#include <cstdint>
#include <vector>

#include "demea/geometry/mesh.hpp"
#include "demea/render/camera.hpp"

namespace demea::render {

// Per pixel, row-major (row * width + column); face -1 where no triangle covers the pixel centre.
struct Raster {
  int width = 0, height = 0;
  std::vector<float> depth;  // camera z in metres; 0 where face is -1
  std::vector<int> face;
  std::vector<Eigen::Vector3f> barycentric;  // perspective-correct weights of the face's corners

  int pixels() const { return width * height; }
};

// Rasterises V (metres) and F with `camera`: a pixel is covered when its centre lies inside the
// projected triangle or on its edge, and keeps the nearest surface (the first face wins a tie). Depth is
// interpolated perspective-correctly. Triangles with a corner closer than 1 mm to the camera
// plane are skipped (the views of random_view never come that close). Both sides are drawn, so
// open meshes such as cloth render from behind too.
Raster rasterise(const Vertices& V_metres, const Faces& F, const Camera& camera);

// The unit normal seen at each covered pixel (interpolated vertex normals, turned towards the
// camera), in camera coordinates; zero where nothing is covered.
std::vector<Eigen::Vector3f> pixel_normals(const Raster& raster, const Vertices& V_metres, const Faces& F,
                                           const Camera& camera);

// Cosine between each covered pixel's normal and the direction towards the camera (1 facing it,
// 0 at grazing angles); 0 where nothing is covered.
std::vector<float> view_cosines(const Raster& raster, const std::vector<Eigen::Vector3f>& normals,
                                const Camera& camera);

}  // namespace demea::render
