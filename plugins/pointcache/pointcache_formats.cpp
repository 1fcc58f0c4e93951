// PC2 and MDD point caches, each with its base mesh beside it (frame 0 as OBJ, named like the
// cache), for Blender's Mesh Cache modifier.
#include <filesystem>

#include "demea/io/atomic_file.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/plugin/plugin.hpp"
#include "point_cache.hpp"

namespace {

enum class CacheFormat { Pc2, Mdd };

class PointCacheWriter : public demea::AnimationWriter {
 public:
  explicit PointCacheWriter(CacheFormat format) : format_(format) {}
  std::vector<std::string> extensions() const override { return {format_ == CacheFormat::Pc2 ? ".pc2" : ".mdd"}; }
  // Blender's Mesh Cache modifier applies the cache with no axis change by default: Blender's Z up.
  demea::UpAxis default_up() const override { return demea::UpAxis::Z; }
  double default_scale(const std::string&) const override { return 1.0; }
  std::vector<std::string> write(const std::string& target, const demea::ExportAnimation& a) const override {
    demea::write_file_atomically(target, [&](std::ostream& out) {
      if (format_ == CacheFormat::Pc2) demea::write_pc2(out, a.frames, target);
      else demea::write_mdd(out, a.frames, a.options.frames_per_second, target);
    });
    const std::string base = std::filesystem::path(target).replace_extension(".obj").string();
    demea::save_obj(base, demea::TriMesh{a.frames[0], a.F});
    return {target, base};
  }

 private:
  CacheFormat format_;
};

void register_point_caches(demea::PluginRegistrar& registrar) {
  registrar.add_animation_writer(std::make_shared<PointCacheWriter>(CacheFormat::Pc2));
  registrar.add_animation_writer(std::make_shared<PointCacheWriter>(CacheFormat::Mdd));
}

}  // namespace

DEMEA_PLUGIN(register_point_caches)
