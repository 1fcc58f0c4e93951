#pragma once
// Writing user files safely: the content goes to a hidden temporary ".<name>.tmp-<pid>" beside
// `path` first and is renamed over `path` only once complete, so a crash, a kill or a full disk
// never leaves a half-written file in its place. A writer killed mid-write (SIGKILL cannot be
// caught) leaves its hidden temporary behind; the next write of the same path removes it.
#include <functional>
#include <ostream>
#include <string>

namespace demea {

// Calls write(stream) on the temporary beside `path`, closes it, then renames it to `path`.
// Throws demea::Error(path, ...) when the folder is not writable or the write fails (full disk,
// file size limit: the message gives the system's reason); the temporary is removed then.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// The hidden temporary this process writes `path` through: "<folder>/.<name>.tmp-<pid>".
std::string atomic_temporary_path(const std::string& path);

// Removes the temporaries of `path` left by writers that no longer run (killed mid-write).
void remove_stale_temporaries(const std::string& path);

}  // namespace demea
