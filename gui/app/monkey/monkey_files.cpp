#include "monkey/monkey_files.hpp"

#include <QImage>
#include <QString>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "demea/data/generators.hpp"
#include "editing/session_file.hpp"
#include "main_window.hpp"

namespace demea::studio {

namespace {

namespace fs = std::filesystem;

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const std::string& path, const std::string& bytes) {
  std::error_code error;
  fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write, error);  // an unreadable one of an earlier run
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// `bytes` with `flips` bytes replaced by random ones in [from, to) of the file.
std::string mutated(std::string bytes, std::mt19937& rng, int flips, double from = 0, double to = 1) {
  if (bytes.empty()) return bytes;
  const auto size = static_cast<double>(bytes.size());
  std::uniform_int_distribution<size_t> at(static_cast<size_t>(from * size),
                                           std::max<size_t>(static_cast<size_t>(from * size), static_cast<size_t>(to * size) - 1));
  std::uniform_int_distribution<int> byte(0, 255);
  for (int k = 0; k < flips; ++k) bytes[std::min(at(rng), bytes.size() - 1)] = static_cast<char>(byte(rng));
  return bytes;
}

std::string truncated(const std::string& bytes, double fraction) {
  return bytes.substr(0, static_cast<size_t>(fraction * static_cast<double>(bytes.size())));
}

}  // namespace

MonkeyFiles make_monkey_files(const MonkeySandbox& sandbox) {
  MonkeyFiles files;
  std::mt19937 rng(1);  // the same bad files on every run
  const std::string in = sandbox.input + "/";
  for (const QString& path : MainWindow::demoModelPaths()) files.bundles.push_back(path.toStdString());
  const std::string hand_path = MainWindow::shippedModelPath("hand-demea-8.demea").toStdString();
  const std::string hand = hand_path.empty() ? std::string() : read_all(hand_path);
  const auto bad = [&](const std::string& name, const std::string& bytes, std::vector<std::string>* also = nullptr) {
    write_all(in + name, bytes);
    files.hostile.push_back(in + name);
    if (also) also->push_back(in + name);
  };

  // Bundles: cut at every depth, and with bytes changed in the header and in the tensors.
  for (const auto& [name, fraction] : std::vector<std::pair<std::string, double>>{
           {"empty.demea", 0.0}, {"cut-0.1.demea", 0.1}, {"cut-0.5.demea", 0.5}, {"cut-0.99.demea", 0.99}})
    bad(name, truncated(hand, fraction));
  bad("cut-8-bytes.demea", hand.substr(0, std::min<size_t>(8, hand.size())));
  for (int k = 0; k < 3; ++k) bad("mutated-header-" + std::to_string(k) + ".demea", mutated(hand, rng, 8, 0, 0.004));
  for (int k = 0; k < 3; ++k) bad("mutated-data-" + std::to_string(k) + ".demea", mutated(hand, rng, 64, 0.004, 1));

  // Sessions: one that opens, then broken and lying ones.
  EditingSession session;
  session.bundle_path = hand_path;
  session.edit.pose.latent.assign(8, 0.5f);
  nlohmann::json good = session_to_json(session);
  write_all(in + "good.demea-session", good.dump(2));
  files.sessions.push_back(in + "good.demea-session");
  const std::string good_text = good.dump(2);
  bad("cut.demea-session", truncated(good_text, 0.5), &files.sessions);
  for (int k = 0; k < 2; ++k) bad("mutated-" + std::to_string(k) + ".demea-session", mutated(good_text, rng, 6), &files.sessions);
  nlohmann::json j = good;
  j["pose"]["latent"] = std::vector<float>(3, 0.0f);
  bad("wrong-latent-size.demea-session", j.dump(), &files.sessions);
  j = good;
  j["pins"] = nlohmann::json::array({{{"node", 999999}, {"position", {0, 0, 0}}}});
  j["handles"] = nlohmann::json::array({{{"node", 888888}, {"target", {0.1, 0, 0}}}});
  bad("nodes-out-of-range.demea-session", j.dump(), &files.sessions);
  j = good;
  j["pose"]["free_ed"] = {{"linear", {{1, 0, 0, 0, 1, 0, 0, 0, 1}}}, {"translation", {{0, 0, 0}}}};
  bad("free-ed-of-one-node.demea-session", j.dump(), &files.sessions);
  j = good;
  j["pose"]["latent"] = std::vector<float>(8, 3.0e38f);
  bad("huge-latent.demea-session", j.dump(), &files.sessions);
  j = good;
  j["bundle"]["path"] = in + "cut-0.5.demea";
  bad("names-a-cut-bundle.demea-session", j.dump(), &files.sessions);
  j = good;
  j["bundle"]["path"] = in + "no-such.demea";
  bad("names-a-missing-bundle.demea-session", j.dump(), &files.sessions);
  j = good;
  j["keyframes"] = nlohmann::json::array({{{"time", -1e300}, {"latent", std::vector<float>(8, 0.0f)}},
                                          {{"time", 1e300}, {"latent", std::vector<float>(2, 0.0f)}}});
  bad("bad-keyframes.demea-session", j.dump(), &files.sessions);

  // Meshes: the hand asset and a small OBJ open; cut, changed and lying ones do not.
  const std::string asset = default_hand_asset_path();
  if (fs::exists(asset)) files.meshes.push_back(asset);
  const std::string tetra = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
  write_all(in + "tetrahedron.obj", tetra);
  files.meshes.push_back(in + "tetrahedron.obj");
  const std::string glb = fs::exists(asset) ? read_all(asset) : std::string();
  bad("cut.glb", truncated(glb, 0.5));
  bad("mutated.glb", mutated(glb, rng, 32));
  bad("cut.obj", truncated(tetra, 0.6));
  bad("nan.obj", "v nan 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n");
  bad("face-out-of-range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2147483647\n");
  bad("empty.obj", "");
  bad("huge-count.ply", "ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\n"
                        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n");
  bad("garbage.stl", mutated(std::string(300, '\0'), rng, 300));
  bad("garbage.off", "OFF\n-5 -3 0\n");

  // PNGs.
  QImage image(32, 32, QImage::Format_Grayscale8);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) image.setPixel(x, y, qRgb(x * 8, y * 8, 128));
  image.save(QString::fromStdString(in + "depth.png"), "PNG");
  files.images.push_back(in + "depth.png");
  const std::string png = read_all(in + "depth.png");
  bad("cut.png", truncated(png, 0.5), &files.images);
  bad("mutated.png", mutated(png, rng, 12), &files.images);
  std::string huge = png;  // the header claims 100000 x 100000 pixels
  if (huge.size() > 24) {
    const unsigned char size[8] = {0, 1, 0x86, 0xA0, 0, 1, 0x86, 0xA0};
    for (int k = 0; k < 8; ++k) huge[static_cast<size_t>(16 + k)] = static_cast<char>(size[k]);
  }
  bad("huge-header.png", huge, &files.images);
  bad("png-named.obj", png);
  bad("png-named.demea", png);
  bad("text-named.png", "not a png\n", &files.images);

  // A folder of frames, folders that are nothing, and what is not a plain file.
  std::error_code error;
  fs::create_directories(in + "frames", error);
  for (int k = 0; k < 3; ++k) {
    fs::copy_file(in + "depth.png", in + "frames/frame-" + std::to_string(k) + ".png", fs::copy_options::overwrite_existing, error);
  }
  fs::create_directories(in + "empty-folder", error);
  fs::create_directories(in + "folder.demea", error);
  fs::create_directories(in + "folder.obj", error);
  fs::create_directories(in + "folder.demea-session", error);
  files.folders = {in + "frames", in + "empty-folder", sandbox.good, in + "no-such-folder", sandbox.input};
  for (const char* name : {"folder.demea", "folder.obj", "folder.demea-session"}) files.hostile.push_back(in + name);
  fs::remove(in + "dangling.demea", error);
  fs::create_symlink(in + "gone.demea", in + "dangling.demea", error);
  files.hostile.push_back(in + "dangling.demea");
  files.hostile.push_back(in + "no-such-file.obj");
  write_all(in + "unreadable.demea", hand);
  ::chmod((in + "unreadable.demea").c_str(), 0);  // root still reads it
  files.hostile.push_back(in + "unreadable.demea");
  for (const char* name : {"fifo.demea", "fifo.obj", "fifo.demea-session", "fifo.png"}) {
    if (!fs::is_fifo(in + name) && ::mkfifo((in + name).c_str(), 0644) != 0) {
      files.note += std::string("no FIFO ") + name + "; ";
      continue;
    }
    files.hostile.push_back(in + name);
  }
  return files;
}

}  // namespace demea::studio
