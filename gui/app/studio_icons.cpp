#include "studio_icons.hpp"

#include <array>

namespace demea::studio {

namespace {

const char* resource_path(StudioIcon icon) {
  switch (icon) {
    case StudioIcon::App: return ":/icons/demea-studio.svg";
    case StudioIcon::Open: return ":/icons/open.svg";
    case StudioIcon::Heatmap: return ":/icons/heatmap.svg";
    case StudioIcon::Export: return ":/icons/export.svg";
    case StudioIcon::Screenshot: return ":/icons/screenshot.svg";
    case StudioIcon::Wireframe: return ":/icons/wireframe.svg";
    case StudioIcon::Graph: return ":/icons/graph.svg";
    case StudioIcon::Ghost: return ":/icons/ghost.svg";
    case StudioIcon::Camera: return ":/icons/camera.svg";
    case StudioIcon::Reset: return ":/icons/reset.svg";
    case StudioIcon::Random: return ":/icons/random.svg";
  }
  return "";
}

}  // namespace

const QIcon& studio_icon(StudioIcon icon) {
  constexpr auto kCount = static_cast<size_t>(StudioIcon::Random) + 1;
  // Never destroyed: the SVG icon engine's plugin may be gone by the time statics are destroyed.
  static auto* const icons = new std::array<QIcon, kCount>;
  QIcon& shared = (*icons)[static_cast<size_t>(icon)];
  if (shared.isNull()) shared = QIcon(resource_path(icon));
  return shared;
}

}  // namespace demea::studio
