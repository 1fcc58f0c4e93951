#pragma once
// Writing user files safely: the content goes to "<path>.tmp-<pid>" first and is renamed over
// `path` only once complete, so a crash or a full disk never leaves a half-written file.
#include <functional>
#include <ostream>
#include <string>

namespace demea {

// Calls write(stream) on a temporary file beside `path`, flushes, then renames it to `path`.
// Throws demea::Error(path, ...) when the folder is not writable or the write fails; the
// temporary file is removed then.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace demea
