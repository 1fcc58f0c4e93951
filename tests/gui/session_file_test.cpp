// Studio's session files under the worst conditions (issue 17), no X server needed: save_session
// SIGKILLed at random moments, repeatedly, leaves the previous session or the new one whole and
// nothing visible beside it; a full disk (RLIMIT_FSIZE) or a read-only folder gives an error
// naming the file and leaves the previous session as it was, with no temporary behind. Also the
// session-file findings of fuzzing (tests/fuzz/fuzz_session_file.cpp).
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <future>
#include <fstream>
#include <iterator>

#include "demea/core/error.hpp"
#include "editing/session_file.hpp"
#include "kill_loop.hpp"

namespace {

namespace fs = std::filesystem;
using namespace demea::studio;

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A long editing session (about 1.5 MB of JSON), so a save takes long enough to be killed inside.
EditingSession long_session(double offset) {
  EditingSession session;
  session.bundle_path = "/models/hand-demea-8.demea";
  session.edit.pose.latent.assign(8, static_cast<float>(offset));
  session.edit.pose.ed = demea::edit::NodeTransforms::identity(300);
  for (int k = 0; k < 400; ++k) {
    Keyframe key;
    key.time = k / 24.0 + offset;
    key.pose.latent.assign(8, static_cast<float>(k) * 0.01f);
    key.pose.ed = demea::edit::NodeTransforms::identity(40);
    session.keyframes.push_back(std::move(key));
  }
  return session;
}

class SessionFile : public ::testing::Test {
 protected:
  fs::path dir_ = fs::temp_directory_path() / ("demea_session_file_" + std::to_string(::getpid()));
  fs::path path_ = dir_ / "edit.demea-session";
  void SetUp() override {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all);
    fs::remove_all(dir_);
  }
  // The message of the demea::Error a save in a child process throws (the child gets `limit`).
  std::string save_failure_in_child(const EditingSession& session, bool as_other_user, rlim_t file_size_limit) {
    const fs::path message = dir_.parent_path() / ("demea_session_message_" + std::to_string(::getpid()));
    const pid_t child = ::fork();
    if (child == 0) {
      std::signal(SIGXFSZ, SIG_IGN);  // the write fails with EFBIG instead of killing the process
      if (file_size_limit != RLIM_INFINITY) {
        const rlimit limit{file_size_limit, file_size_limit};
        ::setrlimit(RLIMIT_FSIZE, &limit);
      }
      if (as_other_user && ::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(4);
      std::string what = "(saved)";
      try {
        save_session(path_.string(), session);
      } catch (const demea::Error& e) {
        what = e.what();
      }
      std::ofstream(message) << what;
      ::_exit(0);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    const std::string what = read_bytes(message);
    fs::remove(message);
    return what;
  }
};

TEST_F(SessionFile, KilledSavesLeaveTheOldSessionOrTheNewOneWhole) {
  const EditingSession versions[2] = {long_session(0.0), long_session(1.0)};
  std::string bytes[2];
  for (int v = 0; v < 2; ++v) {
    save_session(path_.string(), versions[v]);
    bytes[v] = read_bytes(path_);
  }
  bool failed_alone = false;
  const auto report = demea::testing::kill_repeatedly(
      16, dir_, [&](int v) { save_session(path_.string(), versions[v]); },
      [&](int kill) {
        const std::string now = read_bytes(path_);
        EXPECT_TRUE(now == bytes[0] || now == bytes[1]) << "kill " << kill << ": neither session (" << now.size() << " bytes)";
        EXPECT_NO_THROW(load_session(path_.string())) << "kill " << kill;
        for (const auto& entry : fs::directory_iterator(dir_))
          EXPECT_TRUE(entry.path() == path_ || entry.path().filename().string()[0] == '.') << "left " << entry.path();
      },
      &failed_alone);
  EXPECT_FALSE(failed_alone);
  EXPECT_GE(report.mid_write, 3) << "only " << report.mid_write << " of 16 kills landed mid-save";
  EXPECT_EQ(demea::testing::temporaries_in(dir_), 0u) << "the next save did not remove a killed save's temporary";
  std::printf("[ killed    ] session save: %d kills, %d mid-write, one save %.1f ms\n", report.kills, report.mid_write,
              1e3 * report.write_seconds);
}

TEST_F(SessionFile, FullDiskKeepsThePreviousSessionAndNamesTheFile) {
  save_session(path_.string(), long_session(0.0));
  const std::string before = read_bytes(path_);
  const std::string what = save_failure_in_child(long_session(1.0), false, 64 * 1024);
  EXPECT_NE(what.find(path_.string()), std::string::npos) << what;
  EXPECT_NE(what.find("File too large"), std::string::npos) << what;
  EXPECT_EQ(read_bytes(path_), before);
  EXPECT_EQ(demea::testing::temporaries_in(dir_), 0u);
}

TEST_F(SessionFile, ReadOnlyFolderKeepsThePreviousSessionAndNamesTheFile) {
  save_session(path_.string(), long_session(0.0));
  const std::string before = read_bytes(path_);
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                            fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  const std::string what = save_failure_in_child(long_session(1.0), true, RLIM_INFINITY);
  EXPECT_NE(what.find(path_.string()), std::string::npos) << what;
  EXPECT_NE(what.find("Permission denied"), std::string::npos) << what;
  EXPECT_EQ(read_bytes(path_), before);
  EXPECT_EQ(demea::testing::temporaries_in(dir_), 0u);
}

// Found by fuzzing (tests/fuzz/fuzz_session_file.cpp): an unknown solver was refused without
// naming the session file, a field of the wrong kind ("format" an object, "version" text) escaped
// as nlohmann's type_error instead of an error naming the file, and a "version" of -9.2e19 was
// converted to int (undefined behaviour, UBSan); node indices beyond int were truncated; a latent of
// 1e300 (infinite as a float) was accepted and saved as null, a session that did not open again.
TEST(SessionFileFuzzFindings, MalformedFieldsAreRefusedNamingTheFile) {
  const std::string rest = R"("bundle":{"path":"a.demea"},"pose":{"latent":[]},"handles":[],"pins":[])";
  const std::pair<std::string, std::string> cases[] = {
      {R"({"format":"demea-studio-session","version":1,)" + rest + R"(,"solver":{"kind":"hybril"}})", "unknown solver"},
      {R"({"format":{"kind":"hybrid"},"version":1,)" + rest + R"(,"solver":{"kind":"ed"}})", "not a DEMEA Studio session"},
      {R"({"format":"demea-studio-session","version":"1",)" + rest + R"(,"solver":{"kind":"ed"}})", "\"version\""},
      {R"({"format":"demea-studio-session","version":-9.2e19,)" + rest + R"(,"solver":{"kind":"ed"}})", "\"version\""},
      {R"({"format":"demea-studio-session","version":1,"bundle":{"path":"a.demea"},"pose":{"latent":[]},)"
       R"("handles":[{"node":4294967296,"target":[0,0,0]}],"pins":[],"solver":{"kind":"ed"}})", "\"node\""},
      {R"({"format":"demea-studio-session","version":1,"bundle":{"path":"a.demea"},"pose":{"latent":[1e300]},)"
       R"("handles":[],"pins":[],"solver":{"kind":"ed"}})", "finite"},
      {R"({"format":"demea-studio-session","version":1,"bundle":{"path":"a.demea","sha256":7},"pose":{"latent":[]},)"
       R"("handles":[],"pins":[],"solver":{"kind":"ed"}})", "\"sha256\""},
      {R"({"format":"demea-studio-session","version":1,)" + rest +
           R"(,"solver":{"kind":"ed"},"camera":{"position":[0,0,1],"focal_point":[0,0,0],"view_up":[0,1,0],"view_angle":"wide"}})",
       "\"view_angle\""}};
  for (const auto& [text, problem] : cases) {
    try {
      session_from_json(nlohmann::json::parse(text), "edit.demea-session");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const demea::Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("edit.demea-session", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
    }
  }
}

}  // namespace

// The undo history an autosave keeps for crash recovery (issue 31): written and read back step for
// step, snapshots shared between neighbouring steps, and a malformed one refused naming the file.
TEST(SessionFileHistory, UndoHistoryRoundTripsAndMalformedOnesAreRefused) {
  EditHistory history;
  EditSnapshot a, b, c;
  a.pose.latent = {0.f, 1.f};
  b = a;
  b.pose.latent[1] = 2.5f;
  b.pins[3] = Eigen::Vector3d(0.1, 0.2, 0.3);
  c = b;
  c.handles[7] = Eigen::Vector3d(1, 2, 3);
  c.pose.ed = demea::edit::NodeTransforms::identity(9);
  c.solver.kind = demea::edit::SolverKind::Hybrid;
  history.steps.push_back({"Change latent", false, a, b, {}, {}});
  history.steps.push_back({"Drag 1 node", false, b, c, {}, {}});
  Keyframe key;
  key.time = 0.5;
  key.pose = c.pose;
  history.steps.push_back({"Add keyframe at 0.50 s", true, {}, {}, {}, {key}});
  history.index = 2;
  const nlohmann::json j = history_to_json(history);
  EXPECT_EQ(j.at("snapshots").size(), 3u);  // a, b, c once each
  const EditHistory read = history_from_json(nlohmann::json::parse(j.dump()), "x.autosave");
  ASSERT_EQ(read.steps.size(), 3u);
  EXPECT_EQ(read.index, 2);
  EXPECT_EQ(read.steps[0].text, "Change latent");
  EXPECT_TRUE(read.steps[0].edit_before == a && read.steps[0].edit_after == b);
  EXPECT_TRUE(read.steps[1].edit_before == b && read.steps[1].edit_after == c);
  EXPECT_TRUE(read.steps[2].keyframes);
  ASSERT_EQ(read.steps[2].keys_after.size(), 1u);
  EXPECT_EQ(read.steps[2].keys_after[0].time, 0.5);
  EXPECT_TRUE(read.steps[2].keys_after[0].pose == c.pose);
  for (const char* bad : {R"({"snapshots": [], "steps": [{"before": 0, "after": 0}], "index": 0})",
                          R"({"snapshots": [], "steps": [], "index": 1})", R"({"steps": [], "index": 0})",
                          R"({"snapshots": {}, "steps": [], "index": 0})", R"({"snapshots": [], "steps": [], "index": -1})"}) {
    try {
      history_from_json(nlohmann::json::parse(bad), "x.autosave");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const demea::Error& e) {
      EXPECT_NE(std::string(e.what()).find("x.autosave"), std::string::npos) << e.what();
    }
  }
}

// Found by --monkey (issue 31): a FIFO named like a session froze Studio in open(); a session, an
// autosave or a bundle to hash that is a FIFO or a folder is refused at once, naming it.
TEST(SessionFileSpecialFiles, AFifoOrAFolderIsRefusedAtOnceNamingIt) {
  const fs::path dir = fs::temp_directory_path() / "demea_session_special";
  fs::remove_all(dir);
  fs::create_directories(dir / "folder.demea-session");
  const std::string fifo = (dir / "fifo.demea-session").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  for (const std::string& path : {fifo, (dir / "folder.demea-session").string()}) {
    auto session = std::async(std::launch::async, [path] {
      try {
        load_session(path);
      } catch (const demea::Error& e) {
        return std::string(e.what());
      }
      return std::string("accepted");
    });
    auto sha = std::async(std::launch::async, [path] {
      try {
        file_sha256(path);
      } catch (const demea::Error& e) {
        return std::string(e.what());
      }
      return std::string("accepted");
    });
    const bool ready = session.wait_for(std::chrono::seconds(10)) == std::future_status::ready &&
                       sha.wait_for(std::chrono::seconds(10)) == std::future_status::ready;
    if (!ready) {
      std::ofstream unblock(path);  // lets the blocked reader end
      std::ofstream again(path);
      FAIL() << path << ": a reader blocked";
    }
    EXPECT_NE(session.get().find(path), std::string::npos);
    EXPECT_NE(sha.get().find("not a regular file"), std::string::npos);
  }
  fs::remove_all(dir);
}
