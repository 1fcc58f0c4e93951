#pragma once
// Child processes of the download steps (apt-get, dpkg-deb, npm, tar), polled so that progress is
// drawn and Ctrl-C stops them.
#include <functional>
#include <string>

namespace demea::detail {

// 'text' quoted for /bin/sh.
std::string shell_quote(const std::string& text);

// Runs `sh -c command` in `dir`, calling poll() every 200 ms; poll returning false kills the child
// and throws Cancelled. Throws demea::Error(dir, ...) when the command fails.
void run_shell(const std::string& dir, const std::string& command, const std::function<bool()>& poll);

// The standard output of `sh -c command`; empty when it cannot be started.
std::string read_command(const std::string& command);

}  // namespace demea::detail
