#pragma once
// The files a --monkey run opens: the shipped bundles, and deliberately bad ones written into the
// sandbox's input/ folder, the same bytes on every run (so a session that names one restores): truncated
// and mutated bundles, sessions, meshes and PNGs; sessions with out-of-range nodes and wrong sizes;
// a folder, a FIFO, a dangling link and an unreadable file with the extensions Studio opens.
#include <string>
#include <vector>

#include "monkey/monkey_sandbox.hpp"

namespace demea::studio {

struct MonkeyFiles {
  std::vector<std::string> bundles;   // shipped bundles
  std::vector<std::string> hostile;   // bad files of every kind
  std::vector<std::string> meshes;    // meshes that open
  std::vector<std::string> images;    // PNGs, good and bad
  std::vector<std::string> sessions;  // sessions written here, good and bad (the run saves more into out/)
  std::vector<std::string> folders;   // folders to open as datasets or image sequences
  std::string note;                   // what could not be made (a FIFO where the system refuses one)
};

MonkeyFiles make_monkey_files(const MonkeySandbox& sandbox);

}  // namespace demea::studio
