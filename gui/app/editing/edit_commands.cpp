#include "editing/edit_commands.hpp"

namespace demea::studio {

EditStepCommand::EditStepCommand(const QString& text, EditSnapshot before, EditSnapshot after, Apply apply)
    : QUndoCommand(text), before_(std::move(before)), after_(std::move(after)), apply_(std::move(apply)) {}

void EditStepCommand::undo() { apply_(before_); }

void EditStepCommand::redo() {
  if (first_redo_) {
    first_redo_ = false;
    return;
  }
  apply_(after_);
}

}  // namespace demea::studio
