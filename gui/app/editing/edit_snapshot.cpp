#include "editing/edit_snapshot.hpp"

namespace demea::studio {

bool Pose::operator==(const Pose& other) const {
  if (latent != other.latent || ed.has_value() != other.ed.has_value()) return false;
  if (!ed) return true;
  if (ed->num_nodes() != other.ed->num_nodes()) return false;
  return ed->linear == other.ed->linear && ed->translation == other.ed->translation;
}

bool EditSnapshot::operator==(const EditSnapshot& other) const {
  return pose == other.pose && handles == other.handles && pins == other.pins && solver == other.solver;
}

}  // namespace demea::studio
