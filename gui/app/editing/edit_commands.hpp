#pragma once
// The one kind of undo step Studio's editing needs: the edit state before and after, restored
// through a callback. The step is pushed after the edit happened, so its first redo does nothing.
#include <QUndoCommand>
#include <functional>

#include "editing/edit_state.hpp"

namespace demea::studio {

class EditStepCommand : public QUndoCommand {
 public:
  using Apply = std::function<void(const EditSnapshot&)>;
  EditStepCommand(const QString& text, EditSnapshot before, EditSnapshot after, Apply apply);

  void undo() override;
  void redo() override;
  const EditSnapshot& before() const { return before_; }
  const EditSnapshot& after() const { return after_; }

 private:
  EditSnapshot before_, after_;
  Apply apply_;
  bool first_redo_ = true;
};

}  // namespace demea::studio
