#pragma once
// Studio's icons (resources/icons), each loaded once and shared: Qt caches an icon's rendered
// pixmaps under the icon's own serial number, so a fresh QIcon per widget (the latent panel's
// reset buttons, rebuilt on every model load) adds new cache entries on every load.
#include <QIcon>

namespace demea::studio {

enum class StudioIcon { App, Open, Heatmap, Export, Screenshot, Wireframe, Graph, Ghost, Camera, Reset, Random };

// The one shared QIcon of `icon`; call on the GUI thread.
const QIcon& studio_icon(StudioIcon icon);

}  // namespace demea::studio
