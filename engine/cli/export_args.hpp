#pragma once
// The export options every writing command shares: --up, --scale, --fps, --encoding and
// --max-targets, parsed into demea::ExportOptions, and their help entries.
#include <string>
#include <vector>

#include "command.hpp"
#include "demea/io/export_options.hpp"

namespace demea {
class Model;
}

namespace demea::cli {

class ExportArgs {
 public:
  // Reads the export options from `parser` (call before parser.positionals()); `with_animation`
  // adds --fps, --encoding, --max-targets. Throws demea::Error naming the option for a bad value.
  ExportArgs(ArgParser& parser, bool with_animation);
  // The options for `model`: --scale unit names converted from its units, its template's seam map.
  ExportOptions for_model(const Model& model) const;

 private:
  ExportOptions options_;
  std::string scale_;
};

// Help entries of the options above, for a command's Registrar.
std::vector<HelpOption> export_option_help(bool with_animation);

}  // namespace demea::cli
