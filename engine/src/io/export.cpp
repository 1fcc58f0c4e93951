#include "demea/io/export.hpp"

#include <cmath>

#include "demea/io/atomic_file.hpp"
#include "demea/core/error.hpp"
#include "demea/io/gltf.hpp"
#include "demea/plugin/plugin_registry.hpp"

namespace demea {
namespace {

double resolve_scale(const std::string& where, const std::optional<double>& scale, double fallback) {
  const double s = scale.value_or(fallback);
  if (!(s > 0) || !std::isfinite(s)) throw Error(where, "the export scale must be a positive number");
  return s;
}

}  // namespace

void export_mesh(const std::string& path, const TriMesh& mesh, const std::string& data_units,
                 const ExportOptions& options) {
  validate_mesh(mesh, path);
  const auto writer = mesh_writer_for(path);
  const UpAxis up = options.up.value_or(writer->default_up());
  const double scale = resolve_scale(path, options.scale, writer->default_scale(data_units));
  ExportMesh out;
  out.V = to_file_frame(mesh.V, options.data_up, up, scale);
  out.N = export_normals(out.V, mesh.F, options.representative);
  out.F = mesh.F;
  out.name = options.name;
  out.up = up;
  const bool known_units = data_units == "m" || data_units == "cm" || data_units == "mm";
  out.metres_per_unit = known_units ? units_to_metres(data_units) / scale : 0.0;
  write_file_atomically(path, [&](std::ostream& stream) { writer->write(stream, out, path); });
}

std::vector<std::string> export_animation(const std::string& target, const std::vector<Vertices>& frames,
                                          const Faces& F, const std::string& data_units,
                                          const ExportOptions& options, const Progress* progress) {
  if (frames.empty()) throw Error(target, "the animation to export has no frames");
  if (!(options.frames_per_second > 0) || !std::isfinite(options.frames_per_second))
    throw Error(target, "the frame rate must be positive");
  const auto writer = animation_writer_for(target);
  const UpAxis up = options.up.value_or(writer->default_up());
  const double scale = resolve_scale(target, options.scale, writer->default_scale(data_units));
  ExportAnimation animation;
  animation.F = F;
  animation.representative = options.representative;
  animation.options = options;
  animation.frames.reserve(frames.size());
  const auto total = static_cast<long long>(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].rows() != frames[0].rows())
      throw Error(target, "frame " + std::to_string(i) + " has " + std::to_string(frames[i].rows()) +
                              " vertices, frame 0 has " + std::to_string(frames[0].rows()));
    validate_mesh(TriMesh{frames[i], F}, target + " (frame " + std::to_string(i) + ")");
    animation.frames.push_back(to_file_frame(frames[i], options.data_up, up, scale));
    if (progress != nullptr && !progress->update(static_cast<long long>(i) + 1, total, "preparing frames"))
      throw Cancelled();
  }
  return writer->write(target, animation);
}

}  // namespace demea
