#pragma once
// Studio's undo steps: a value before and after an edit (the edit state, or the keyframes),
// restored through a callback. The step is pushed after the edit happened, so its first redo
// does nothing.
#include <QUndoCommand>
#include <functional>
#include <vector>

#include "editing/edit_state.hpp"
#include "editing/keyframes.hpp"

namespace demea::studio {

template <typename Value>
class StepCommand : public QUndoCommand {
 public:
  using Apply = std::function<void(const Value&)>;
  StepCommand(const QString& text, Value before, Value after, Apply apply)
      : QUndoCommand(text), before_(std::move(before)), after_(std::move(after)), apply_(std::move(apply)) {}

  void undo() override { apply_(before_); }
  void redo() override {
    if (first_redo_) {
      first_redo_ = false;
      return;
    }
    apply_(after_);
  }
  const Value& before() const { return before_; }
  const Value& after() const { return after_; }

 private:
  Value before_, after_;
  Apply apply_;
  bool first_redo_ = true;
};

using EditStepCommand = StepCommand<EditSnapshot>;
using KeyframesStepCommand = StepCommand<std::vector<Keyframe>>;

}  // namespace demea::studio
