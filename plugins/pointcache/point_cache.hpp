#pragma once
// Point caches for Blender's Mesh Cache modifier (and 3ds Max, Maya, LightWave):
//   PC2 (little-endian): "POINTCACHE2\0", int32 version 1, int32 vertex count, float32 start
//       frame, float32 sampling, int32 frame count, then float32 x y z per vertex per frame.
//   MDD (big-endian): int32 frame count, int32 vertex count, float32 time (s) per frame, then
//       float32 x y z per vertex per frame.
#include <ostream>
#include <string>
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea {

struct PointCache {
  std::vector<Vertices> frames;  // every frame has the same vertex count
  double start_frame = 0;        // PC2 only
  double sampling = 1;           // PC2 only: frames between samples
  std::vector<double> times;     // MDD only: seconds per frame
};

// Serialise frames (float32). Throw demea::Error naming `where` for no frames, frames of
// different vertex counts, or more than 2^31 - 1 vertices or frames.
void write_pc2(std::ostream& out, const std::vector<Vertices>& frames, const std::string& where,
               double start_frame = 0, double sampling = 1);
void write_mdd(std::ostream& out, const std::vector<Vertices>& frames, double frames_per_second,
               const std::string& where);

// Read a whole file. Throw demea::Error(path, ...) for a missing file, a wrong magic or version, or
// a size that does not match the header.
PointCache read_pc2(const std::string& path);
PointCache read_mdd(const std::string& path);

}  // namespace demea
